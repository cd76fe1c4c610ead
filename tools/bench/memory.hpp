#pragma once
// Peak resident memory of this process over a stretch of time: Linux keeps the high-water mark
// (VmHWM in /proc/self/status), and writing "5" to /proc/self/clear_refs resets it to the current
// resident size. Where the reset is refused, peaks are the process's peak so far.
namespace mfcalib::bench {

class PeakMemory {
 public:
  PeakMemory();
  bool resettable() const { return resettable_; }
  /// Starts a new stretch: the high-water mark becomes the current resident size.
  void reset();
  /// The high-water mark since the last reset, megabytes (10^6 bytes); < 0 when unknown.
  double peakMb() const;

 private:
  bool resettable_ = false;
};

}  // namespace mfcalib::bench
