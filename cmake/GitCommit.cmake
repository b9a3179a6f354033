# The commit is compiled into the program and written into every output file;
# a dirty tree is marked so results from uncommitted code are recognisable.
# Included at configure time (for the summary line) and, through
# WriteVersion.cmake, at every build, so a rebuild after a commit never
# stamps files with the commit the tree was configured at.
if(NOT DEFINED RHEO2D_SOURCE_DIR)
  set(RHEO2D_SOURCE_DIR ${CMAKE_SOURCE_DIR})
endif()
execute_process(COMMAND git -C ${RHEO2D_SOURCE_DIR} describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE RHEO2D_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE _git_rc)
if(NOT _git_rc EQUAL 0 OR RHEO2D_GIT_COMMIT STREQUAL "")
  set(RHEO2D_GIT_COMMIT "unknown")
endif()
