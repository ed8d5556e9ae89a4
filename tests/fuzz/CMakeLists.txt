# libFuzzer harnesses (issue 7). Configured only with clang and BLEEDFOIL_FUZZ=ON; tools/fuzz.sh
# configures build-fuzz this way, builds the harnesses and runs each for a given time.
#
# Every module library is compiled with coverage instrumentation (-fsanitize=fuzzer-no-link) and
# AddressSanitizer + UndefinedBehaviorSanitizer (aborting on the first report), so that libFuzzer
# sees the coverage of the parsers and a memory error or UB anywhere is a crash. Executables that
# link those libraries get the sanitizer runtimes through the libraries' INTERFACE link options.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "BLEEDFOIL_FUZZ=ON needs clang (libFuzzer); this is ${CMAKE_CXX_COMPILER_ID}: "
                  "the fuzz harnesses are not built. Configure a separate build directory with "
                  "CC=clang CXX=clang++ (tools/fuzz.sh does).")
  return()
endif()

set(BF_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined)
foreach(lib bf_core bf_control bf_linalg bf_mesh bf_ale bf_flow bf_io bf_app)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${BF_FUZZ_SAN}
                                        -fno-omit-frame-pointer)
  target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
endforeach()

# One executable per harness: fuzz_<name> from <name>.cpp.
foreach(h config gmsh checkpoint)
  add_executable(fuzz_${h} ${CMAKE_CURRENT_SOURCE_DIR}/${h}.cpp)
  target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${BF_FUZZ_SAN} -fno-omit-frame-pointer)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${BF_FUZZ_SAN})
  set_target_properties(fuzz_${h} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
target_link_libraries(fuzz_config PRIVATE bf_app)
target_compile_definitions(fuzz_config PRIVATE BLEEDFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fuzz_gmsh PRIVATE bf_mesh)
target_link_libraries(fuzz_checkpoint PRIVATE bf_io)

# A smoke test per harness: it runs its seed corpus once (every seed must pass).
foreach(h config gmsh checkpoint)
  add_test(NAME fuzz.${h}.seeds
           COMMAND fuzz_${h} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  set_tests_properties(fuzz.${h}.seeds PROPERTIES LABELS "fuzz")
endforeach()
