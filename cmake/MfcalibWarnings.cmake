# Warnings for the project's own targets only (third-party headers are included as SYSTEM).
function(mfcalib_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()
