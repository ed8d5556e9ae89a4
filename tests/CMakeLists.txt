find_package(GTest REQUIRED)
include(GoogleTest)

# One unit-test executable per module, sources globbed from tests/unit/<module>/.
foreach(mod core mesh ale linalg flow io control app)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${mod}/*.cpp)
  if(srcs)
    add_executable(test_${mod} ${srcs})
    if(mod STREQUAL "app")
      target_link_libraries(test_${mod} PRIVATE bf_app GTest::gtest_main GTest::gmock)
    else()
      target_link_libraries(test_${mod} PRIVATE bf_${mod} GTest::gtest_main GTest::gmock)
    endif()
    target_compile_definitions(test_${mod} PRIVATE
      BLEEDFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      BLEEDFOIL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
      BLEEDFOIL_BINARY="$<TARGET_FILE:bleedfoil>")
    gtest_discover_tests(test_${mod} PROPERTIES LABELS "unit;${mod}" DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# Verification tests (coarse versions of the studies in tools/verify.sh).
file(GLOB vsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/verification/*.cpp)
if(vsrcs AND NOT BLEEDFOIL_SANITIZE)
  add_executable(test_verification ${vsrcs})
  target_link_libraries(test_verification PRIVATE bf_app GTest::gtest_main)
  target_compile_definitions(test_verification PRIVATE
    BLEEDFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BLEEDFOIL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(test_verification PROPERTIES LABELS "verification" DISCOVERY_TIMEOUT 60)
endif()

# End-to-end tests of the executable: tests/regression/*.sh, each run with the binary path.
file(GLOB rtests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regression/*.sh)
foreach(t ${rtests})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME regression.${n} COMMAND bash ${t} $<TARGET_FILE:bleedfoil> ${PROJECT_SOURCE_DIR})
  set_tests_properties(regression.${n} PROPERTIES LABELS "regression")
endforeach()

if(BLEEDFOIL_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(b ${bsrcs})
    get_filename_component(n ${b} NAME_WE)
    add_executable(${n} ${b})
    target_link_libraries(${n} PRIVATE bf_app benchmark::benchmark)
    target_compile_definitions(${n} PRIVATE
      BLEEDFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BLEEDFOIL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    set_target_properties(${n} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
endif()

# libFuzzer harnesses (tests/fuzz): fuzzing only with BLEEDFOIL_FUZZ=ON and clang (tools/fuzz.sh).
# Otherwise each harness is linked with a replay driver and runs its seed corpus as a test, so
# the harnesses compile with every change.
if(BLEEDFOIL_FUZZ)
  add_subdirectory(fuzz)
else()
  set(fuzz_dir ${PROJECT_SOURCE_DIR}/tests/fuzz)
  foreach(h config gmsh checkpoint)
    add_executable(replay_${h} ${fuzz_dir}/${h}.cpp ${fuzz_dir}/replay_main.cpp)
    target_compile_definitions(replay_${h} PRIVATE BLEEDFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set_target_properties(replay_${h} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    add_test(NAME fuzz.${h}.replay COMMAND replay_${h} ${fuzz_dir}/corpus/${h})
    set_tests_properties(fuzz.${h}.replay PROPERTIES LABELS "unit")
  endforeach()
  target_link_libraries(replay_config PRIVATE bf_app)
  target_link_libraries(replay_gmsh PRIVATE bf_mesh)
  target_link_libraries(replay_checkpoint PRIVATE bf_io)
endif()
