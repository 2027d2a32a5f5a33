// CsvReader on its own: block boundaries, line numbers, number parsing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "SessionTestUtil.h"
#include "io/CsvReader.h"

namespace actuate::test {
namespace {

using ::testing::HasSubstr;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CsvReader, RowsAcrossBlockBoundaries) {
  // Larger than the reader's 4 MiB block, with CRLF and rows of varying length.
  const fs::path file = scratchFolder() / "big.csv";
  std::string text = "i,value,label\r\n";
  const int rows = 200000;
  for (int i = 0; i < rows; ++i)
    text += std::to_string(i) + "," + std::to_string(i * 0.25) + "," + std::string(i % 13, 'x') +
            "\r\n";
  writeText(file, text);
  ASSERT_GT(text.size(), std::size_t{5} << 20);

  CsvReader csv(file);
  EXPECT_EQ(csv.columns(), (std::vector<std::string>{"i", "value", "label"}));
  EXPECT_NEAR(static_cast<double>(csv.estimatedRowCount()), rows, rows * 0.1);
  int n = 0;
  while (csv.next()) {
    ASSERT_EQ(csv.integer(0), n);
    ASSERT_EQ(csv.number(1), n * 0.25);
    ASSERT_EQ(csv.field(2).size(), static_cast<std::size_t>(n % 13));
    ASSERT_EQ(csv.line(), n + 2);
    ++n;
  }
  EXPECT_EQ(n, rows);
}

TEST(CsvReader, LineLongerThanABlock) {
  const fs::path file = scratchFolder() / "wide.csv";
  const std::string longField(6 << 20, 'y');
  writeText(file, "a,b\n1," + longField + "\n2,3");  // no final line ending
  CsvReader csv(file);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.field(1).size(), longField.size());
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.number(1), 3.0);
  EXPECT_EQ(csv.line(), 3);
  EXPECT_FALSE(csv.next());
}

TEST(CsvReader, BlankLinesKeepLineNumbers) {
  const fs::path file = scratchFolder() / "blank.csv";
  writeText(file, "a,b\n\n1,2\r\n\r\n3,x\n");
  CsvReader csv(file);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 3);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 5);
  const std::string message = errorOf([&] { csv.number(1); });
  EXPECT_THAT(message, HasSubstr("blank.csv:5: b: 'x' is not a number"));
}

TEST(CsvReader, Numbers) {
  const fs::path file = scratchFolder() / "numbers.csv";
  writeText(file, "v\n1e-3\n-2.5E+2\n+7\n.5\n 42 \n3.0\n1e-400\n");
  CsvReader csv(file);
  const double expected[] = {1e-3, -250, 7, 0.5, 42, 3};
  for (double e : expected) {
    ASSERT_TRUE(csv.next());
    EXPECT_EQ(csv.number(0), e);
  }
  EXPECT_EQ(csv.integer(0), 3);
  ASSERT_TRUE(csv.next());
  EXPECT_THAT(errorOf([&] { csv.number(0); }),
              HasSubstr("numbers.csv:8: v: '1e-400' is out of range"));
}

TEST(CsvReader, MissingFileAndEmptyHeader) {
  const fs::path folder = scratchFolder();
  EXPECT_THAT(errorOf([&] { CsvReader csv(folder / "none.csv"); }),
              HasSubstr("none.csv: file not found"));
  writeText(folder / "empty.csv", "\n1,2\n");
  EXPECT_THAT(errorOf([&] { CsvReader csv(folder / "empty.csv"); }),
              HasSubstr("empty.csv:1: empty header row"));
  writeText(folder / "hole.csv", "a,,b\n");
  EXPECT_THAT(errorOf([&] { CsvReader csv(folder / "hole.csv"); }),
              HasSubstr("hole.csv:1: column 2 has an empty name"));
}

}  // namespace
}  // namespace actuate::test
