// Internal text helpers shared by the map and path file readers (not installed).
#pragma once

#include <cctype>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "voxroad/error.hpp"

namespace voxroad::io_detail {

/// Deflate (zlib, gzip, PNG) expands its input at most this many times: a file's compressed
/// bytes bound what it can decompress to, which readers check before allocating.
inline constexpr std::uint64_t kMaxDeflateRatio = 1032;

/// `s` without leading and trailing spaces, tabs, carriage returns and newlines.
inline std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && space(s.front())) {
    s.remove_prefix(1);
  }
  while (!s.empty() && space(s.back())) {
    s.remove_suffix(1);
  }
  return s;
}

/// The header of a CSV text: its first line that is not blank (nor, with `comments`, a line
/// starting with '#'), without blanks and tabs; a UTF-8 byte order mark on the first line is
/// tolerated. `line_no` counts the lines read. Empty at the end of the text.
inline std::string readCsvHeader(std::istream& in, std::size_t& line_no, bool comments) {
  std::string line;
  std::string header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    std::string_view l = trim(line);
    if (line_no == 1 && l.substr(0, 3) == "\xEF\xBB\xBF") l = trim(l.substr(3));
    if (comments && !l.empty() && l.front() == '#') continue;
    for (const char c : l) {
      if (c != ' ' && c != '\t') header += c;
    }
  }
  return header;
}

/// `s` in ASCII lower case.
inline std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

/// The number `s` holds, all of it (no spaces): std::from_chars, so correctly rounded and
/// independent of the C locale's decimal separator. A leading '+' is accepted (not "+-" or
/// "++"); for floating-point types "nan", "inf" and "infinity" are too (callers that need finite
/// values check). nullopt for anything else.
template <typename T>
std::optional<T> parseNumber(std::string_view s) {
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return std::nullopt;
  }
  if (s.empty()) return std::nullopt;
  T value{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return value;
}

/// The whole content of a regular file, in one read.
/// @throws InputError "<kind> '<path>': ..." if it is missing, not a regular file or unreadable.
inline std::string readWholeFile(const std::string& path, std::string_view kind) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throwInputError(kind, " '", path, "': ",
                    std::filesystem::exists(path, ec) ? "not a regular file" : "file not found");
  }
  const auto close = [](std::FILE* f) { std::fclose(f); };
  const std::unique_ptr<std::FILE, decltype(close)> file(std::fopen(path.c_str(), "rb"), close);
  if (!file) throwInputError(kind, " '", path, "': cannot open the file for reading");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throwInputError(kind, " '", path, "': cannot determine the file size");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  const std::size_t got = std::fread(bytes.data(), 1, bytes.size(), file.get());
  if (got != bytes.size() || std::ferror(file.get())) {
    throwInputError(kind, " '", path, "': reading the file failed");
  }
  return bytes;
}

/// A printable excerpt of untrusted text for error messages.
inline std::string excerpt(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (char c : s.substr(0, kMax)) {
    out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  if (s.size() > kMax) out += "...";
  return out;
}

}  // namespace voxroad::io_detail
