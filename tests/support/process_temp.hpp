#pragma once
// This test process's temporary folders (support/test_main.cpp removes them at exit).

namespace mfcalib::test {

/// Removes the entries of the system temp dir named "mfcalib_..." that hold this process's id as a
/// whole "_<pid>" token (followed by the end of the name or "_"): the folders tests make there.
void removeThisProcessTempDirs();

}  // namespace mfcalib::test
