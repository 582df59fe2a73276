#pragma once
// Per-thread scratch objects kept between calls, one per image size. Matching alternates
// between pyramid levels (640x480, 320x240, ...): a single cached buffer would be reallocated
// (and its fresh pages faulted in) twice per frame, which cost more than the arithmetic.
namespace posemotion::linemod {

// The calling thread's scratch object of type S for images of rows x cols, distinct for every
// Tag (one tag per call site). Up to 4 sizes per tag are kept (the oldest is reused beyond).
template <class Tag, class S>
S& sized_scratch(int rows, int cols) {
  struct Slot {
    int rows = -1, cols = -1;
    S value;
  };
  static thread_local Slot slots[4];
  static thread_local int next = 0;
  for (Slot& slot : slots)
    if (slot.rows == rows && slot.cols == cols) return slot.value;
  Slot& slot = slots[next];
  next = (next + 1) % 4;
  slot.rows = rows;
  slot.cols = cols;
  return slot.value;
}

}  // namespace posemotion::linemod
