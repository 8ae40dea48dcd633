# Writes OUT (a header defining DEMCAL_VERSION) from the project version and `git describe`, at
# build time, touching it only when the text changes (so a commit does not rebuild everything).
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE git OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT git)
  set(git "unknown")
endif()
set(text "// Generated at build time by cmake/version.cmake.\n#pragma once\n#define DEMCAL_VERSION \"${VERSION}+${git}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
