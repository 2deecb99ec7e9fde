# Fails if BINARY's dynamic section lists a NEEDED library whose name contains FORBIDDEN.
#   -DOBJDUMP=<objdump> -DBINARY=<file> -DFORBIDDEN=<name part>
execute_process(COMMAND "${OBJDUMP}" -p "${BINARY}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OBJDUMP} -p ${BINARY} failed (${rc}): ${err}")
endif()
if(NOT out MATCHES "NEEDED")
  message(FATAL_ERROR "no NEEDED entries in the output of ${OBJDUMP} -p ${BINARY}:\n${out}")
endif()
string(REGEX MATCHALL "NEEDED[ \t]+[^\n]*${FORBIDDEN}[^\n]*" hits "${out}")
if(hits)
  message(FATAL_ERROR "${BINARY} needs ${hits}")
endif()
