# rheo2d::driver — the program's pieces (scene files, HDF5 store, CLI), and the
# `rheo2d` executable. Glues core and parallel.
file(GLOB_RECURSE RHEO2D_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RHEO2D_DRIVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# The version header, with the commit of the tree at build time (not at
# configure time: cmake/WriteVersion.cmake runs at every build).
set(RHEO2D_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp)
add_custom_target(rheo2d_version
  COMMAND ${CMAKE_COMMAND} -DRHEO2D_SOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in -DOUT=${RHEO2D_VERSION_HEADER}
          -DPROJECT_VERSION=${PROJECT_VERSION} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
          "-DRHEO2D_SANITIZE=${RHEO2D_SANITIZE}" -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${RHEO2D_VERSION_HEADER}
  COMMENT "rheo2d version header (commit)" VERBATIM)
add_library(rheo2d_driver STATIC ${RHEO2D_DRIVER_SOURCES})
add_dependencies(rheo2d_driver rheo2d_version)
add_library(rheo2d::driver ALIAS rheo2d_driver)
target_include_directories(rheo2d_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rheo2d_driver PUBLIC rheo2d::core rheo2d::parallel hdf5::hdf5
                      spdlog::spdlog CLI11::CLI11 tomlplusplus::tomlplusplus)
add_executable(rheo2d main.cpp)
target_link_libraries(rheo2d PRIVATE rheo2d::driver)
