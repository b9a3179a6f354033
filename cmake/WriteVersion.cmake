# cmake -P script run at every build (driver/CMakeLists.txt): writes the
# version header from the commit now. configure_file rewrites it only when
# its text changes, so nothing recompiles unless the commit did.
# Inputs: RHEO2D_SOURCE_DIR, IN, OUT, PROJECT_VERSION, CMAKE_BUILD_TYPE, RHEO2D_SANITIZE.
include(${CMAKE_CURRENT_LIST_DIR}/GitCommit.cmake)
configure_file(${IN} ${OUT} @ONLY)
