// The sanitizer build reports, and stops on, each kind of undefined behaviour its preset names.
// GCC's -fsanitize=undefined leaves out float-cast-overflow (a double too large for the integer
// it is cast to), which the fuzzer once found in our code: the preset adds it by name.
#include <gtest/gtest.h>

#include <climits>
#include <cstddef>

namespace {

#ifdef ACTUATE_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// volatile: the compiler must not fold the undefined operation away at compile time.
// The results go to a volatile too, so that an unused result cannot be dropped.
volatile int sink = 0;

int castToInt(double v) {
  volatile double d = v;
  sink = static_cast<int>(d);
  return sink;
}

int addInts(int a, int b) {
  volatile int x = a;
  volatile int y = b;
  sink = x + y;
  return sink;
}

void writeAt(std::size_t index) {
  char* p = new char[8];
  volatile std::size_t i = index;
  p[i] = 1;
  sink = p[i];
  delete[] p;
}

TEST(Sanitizers, FloatCastOverflowStopsTheProgram) {
  if (!kSanitized) GTEST_SKIP() << "not a sanitizer build (the asan preset)";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EQ(castToInt(2.5e9 / 2), 1250000000);  // in range: no report
  EXPECT_DEATH(castToInt(1e10), "outside the range of representable values");
  EXPECT_DEATH(castToInt(-1e300), "outside the range of representable values");
}

TEST(Sanitizers, SignedOverflowStopsTheProgram) {
  if (!kSanitized) GTEST_SKIP() << "not a sanitizer build (the asan preset)";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EQ(addInts(INT_MAX - 1, 1), INT_MAX);
  EXPECT_DEATH(addInts(INT_MAX, 1), "signed integer overflow");
}

TEST(Sanitizers, HeapOverflowStopsTheProgram) {
  if (!kSanitized) GTEST_SKIP() << "not a sanitizer build (the asan preset)";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  writeAt(7);  // in bounds: no report
  // UBSan's object-size check or ASan itself, whichever sees the write first.
  EXPECT_DEATH(writeAt(8), "heap-buffer-overflow|insufficient space for an object");
}

}  // namespace
