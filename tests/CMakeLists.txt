# One executable per folder; ctest sees every test case with labels.
include(GoogleTest)
function(rheo2d_test_folder folder label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE rheo2d::driver GTest::gtest_main)
  target_compile_definitions(test_${folder} PRIVATE
      RHEO2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RHEO2D_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(test_${folder} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()
rheo2d_test_folder(core unit)
rheo2d_test_folder(parallel unit)
rheo2d_test_folder(driver unit)
# The contraction test is compiled for FMA hardware whatever the build's
# target, so that it sees what the project's flags let the compiler do
# where fused multiply-adds exist (it skips itself on a CPU without FMA).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(core/test_floating_point.cpp PROPERTIES COMPILE_OPTIONS -mfma)
endif()
# The command tests run the program itself: build it with them.
add_dependencies(test_driver rheo2d)
rheo2d_test_folder(physics physics)
# Every parameter at the ends of its range (tests/extremes): in the Release leg.
rheo2d_test_folder(extremes extremes)
# The architecture map (README.md's folders, docs/architecture.md's files)
# names every file under core/, parallel/ and driver/.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME ArchitectureMap
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture_map.py ${PROJECT_SOURCE_DIR})
set_tests_properties(ArchitectureMap PROPERTIES LABELS unit)
# tools/same_results.py, the check that a change leaves results to the bit.
add_test(NAME SameResultsTool
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/same_results_test.sh $<TARGET_FILE:rheo2d> ${PROJECT_SOURCE_DIR})
set_tests_properties(SameResultsTool PROPERTIES LABELS unit)
