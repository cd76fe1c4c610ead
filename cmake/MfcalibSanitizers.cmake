# Hardening builds (docs/reliability.md).
#   MFCALIB_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer on everything the project
#                        builds (libraries, tools, tests). scripts/sanitize.sh runs the suite with it.
#   MFCALIB_FUZZ=ON      clang only: the libFuzzer targets in fuzz/ (scripts/fuzz.sh), with the
#                        project's reader code instrumented for coverage and ASan + UBSan.
# Third-party libraries come from Debian and are not instrumented; ASan still sees their heap use.
option(MFCALIB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MFCALIB_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies the sanitizers)" OFF)

if(MFCALIB_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MFCALIB_FUZZ=ON needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

if(MFCALIB_SANITIZE OR MFCALIB_FUZZ)
  # -fno-sanitize-recover: undefined behaviour fails the test (or the fuzz run) instead of printing
  # a line nobody reads. Frame pointers give readable stacks at little cost.
  set(MFCALIB_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer)
  add_compile_options(${MFCALIB_SANITIZER_FLAGS})
  if(MFCALIB_SANITIZE AND NOT MFCALIB_FUZZ)
    add_compile_options(-g1)  # file:line in the reports of a Release build, at little build cost
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

if(MFCALIB_FUZZ)
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main().
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
