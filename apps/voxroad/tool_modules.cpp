#include "tool_modules.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>

namespace voxroad::cli {

void* moduleEntry(const std::string& file, const char* symbol) {
  static std::mutex mutex;
  static std::map<std::string, void*> loaded;  // modules stay loaded until the process ends
  const std::lock_guard<std::mutex> lock(mutex);
  void*& handle = loaded[file];
  if (handle == nullptr) {
    std::error_code ec;
    const std::filesystem::path tool = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) {
      throwInputError("module '", file, "': cannot find the tool's folder: ", ec.message());
    }
    const std::filesystem::path here = tool.parent_path() / file;
    const std::filesystem::path installed =
        (tool.parent_path() / VOXROAD_MODULE_DIR_FROM_BIN / file).lexically_normal();
    const std::filesystem::path path = std::filesystem::exists(here, ec) ? here : installed;
    if (!std::filesystem::exists(path, ec)) {
      throwInputError("module '", file, "' not found in ", tool.parent_path().string(), " nor in ",
                      installed.parent_path().string());
    }
    handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      throwInputError("module '", path.string(), "': cannot load it: ", dlerror());
    }
  }
  void* entry = dlsym(handle, symbol);
  if (entry == nullptr) {
    throwInputError("module '", file, "': no entry point '", symbol,
                    "' (a module of another voxroad version?)");
  }
  return entry;
}

}  // namespace voxroad::cli
