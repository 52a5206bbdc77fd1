// Tests of the rotor-commands CSV reader: good tables, exact numbers, and every class of bad input.
#include "tools/scenario/rotor_commands_csv.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/input_file.h"
#include "tests/tools/scenario/odd_files.h"

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;

const std::string kHeader = "t,w0,w1,w2,w3\n";  // a lone module: 4 rotors

RotorCommandTable parse(const std::string& text, std::size_t rotors = 4) {
  return parse_rotor_commands(text, "cmds.csv", "as/written.csv", rotors);
}

// The one-line message for `text` with `rotors` columns, or "(no error)".
std::string error_of(const std::string& text, std::size_t rotors = 4) {
  try {
    parse(text, rotors);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---- good input ----

TEST(RotorCommandsCsv, ReadsTheNumbersRowMajor) {
  const RotorCommandTable table = parse(kHeader + "0,100,200,300,400\n0.25,1,2,3,4\n3,0,0,0,1e3\n");
  EXPECT_EQ(table.file, "as/written.csv");
  EXPECT_EQ(table.rotors, 4u);
  EXPECT_EQ(table.t_s, (std::vector<double>{0.0, 0.25, 3.0}));
  EXPECT_EQ(table.speed_rad_s, (std::vector<double>{100, 200, 300, 400, 1, 2, 3, 4, 0, 0, 0, 1000}));
  EXPECT_FALSE(table.empty());
}

TEST(RotorCommandsCsv, NumbersAreExactAndLocaleFree) {
  const RotorCommandTable table =
      parse(kHeader + "0.1,0.30000000000000004,1.716e-6,+2.5,5e-324\n1.5e-1,.5,5.,1E+2,1797.6931348623157\n");
  EXPECT_EQ(table.t_s[0], 0.1);
  EXPECT_EQ(table.t_s[1], 0.15);
  EXPECT_EQ(table.speed_rad_s[0], 0.1 + 0.2);
  EXPECT_EQ(table.speed_rad_s[1], 1.716e-6);
  EXPECT_EQ(table.speed_rad_s[2], 2.5);
  EXPECT_EQ(table.speed_rad_s[3], 5e-324);
  EXPECT_EQ(table.speed_rad_s[4], 0.5);
  EXPECT_EQ(table.speed_rad_s[5], 5.0);
  EXPECT_EQ(table.speed_rad_s[6], 100.0);
  EXPECT_EQ(table.speed_rad_s[7], 1797.6931348623157);
}

TEST(RotorCommandsCsv, CommentsBlanksSpacesCrlfAndByteOrderMark) {
  const std::string text =
      "\xEF\xBB\xBF# open-loop spin-up\r\n"
      "\r\n"
      "  t , rotor 1 (p1) , rotor 2 (p2),r3,\tr4\r\n"
      "   # a comment between rows\r\n"
      "0 , 100 ,\t200, 300 , 400\r\n"
      "\t\n"
      "1,150,250,350,450";  // no newline at the end
  const RotorCommandTable table = parse(text);
  EXPECT_EQ(table.t_s, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(table.speed_rad_s, (std::vector<double>{100, 200, 300, 400, 150, 250, 350, 450}));
}

TEST(RotorCommandsCsv, FirstRowMayStartAfterZero) {
  EXPECT_EQ(parse(kHeader + "2.5,1,1,1,1\n").t_s, (std::vector<double>{2.5}));
  EXPECT_EQ(parse(kHeader + "-0,1,1,1,1\n").t_s.size(), 1u);  // -0 is 0
}

TEST(RotorCommandsCsv, ReadsAFileFromDisk) {
  const fs::path file = fs::temp_directory_path() / ("ftasim_csv_test_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(file, std::ios::binary) << kHeader << "0,10,20,30,40\n";
  const RotorCommandTable table = read_rotor_commands(file.string(), "cmds.csv", 4);
  fs::remove(file);
  EXPECT_EQ(table.file, "cmds.csv");
  EXPECT_EQ(table.speed_rad_s, (std::vector<double>{10, 20, 30, 40}));
}

// ---- the header ----

TEST(RotorCommandsCsv, WrongNumberOfRotorColumns) {
  // Too few: just past the end of the line; too many: at the first surplus column.
  EXPECT_EQ(error_of("t,a,b,c\n0,1,2,3\n"), "cmds.csv:1:8: expected 4 rotor columns after t for the level-0 assembly, got 3");
  EXPECT_EQ(error_of("t,a,b,c,d,e\n"), "cmds.csv:1:11: expected 4 rotor columns after t for the level-0 assembly, got 5");
  std::string fifteen = "t";
  for (int r = 0; r < 15; ++r) fifteen += fmt::format(",w{}", r);
  EXPECT_EQ(error_of(fifteen + "\n", 16),
            fmt::format("cmds.csv:1:{}: expected 16 rotor columns after t for the level-1 assembly, got 15", fifteen.size() + 1));
  EXPECT_EQ(error_of("# a comment\n\nt,a\n", 16), "cmds.csv:3:4: expected 16 rotor columns after t for the level-1 assembly, got 1");
  EXPECT_EQ(error_of("t,a,b\n", 5), "cmds.csv:1:6: expected 5 rotor columns after t, got 2");  // no assembly has 5
}

TEST(RotorCommandsCsv, ColumnsCountCharactersNotBytes) {
  EXPECT_EQ(error_of("t,\xc3\xa9,\xe2\x86\x92,c,d,e\n"),  // "é" and "→" are one column each
            "cmds.csv:1:11: expected 4 rotor columns after t for the level-0 assembly, got 5");
}

TEST(RotorCommandsCsv, FirstColumnIsT) {
  EXPECT_EQ(error_of("time,a,b,c,d\n0,1,2,3,4\n"),
            "cmds.csv:1:1: expected a header line whose first column is t (the time in seconds), got \"time\"");
  EXPECT_EQ(error_of("0,1,2,3,4\n"),  // the header forgotten
            "cmds.csv:1:1: expected a header line whose first column is t (the time in seconds), got \"0\"");
  EXPECT_EQ(error_of(" ,a,b,c,d\n"),
            "cmds.csv:1:1: expected a header line whose first column is t (the time in seconds), got nothing");
}

TEST(RotorCommandsCsv, RotorColumnsMustBeNamed) {
  EXPECT_EQ(error_of("t,a,,c,d\n"), "cmds.csv:1:5: expected a name for the column of rotor 1, got nothing");
  EXPECT_EQ(error_of("t,a,b,c,  \n"), "cmds.csv:1:9: expected a name for the column of rotor 3, got nothing");
}

// ---- the rows ----

TEST(RotorCommandsCsv, WrongNumberOfValuesInARow) {
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,4\n1,1,2,3\n"), "cmds.csv:3:8: expected 5 values (t and 4 rotor speeds), got 4");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,4,\n"), "cmds.csv:2:11: expected 5 values (t and 4 rotor speeds), got 6");
  EXPECT_EQ(error_of(kHeader + "0;1;2;3;4\n"), "cmds.csv:2:10: expected 5 values (t and 4 rotor speeds), got 1");
}

TEST(RotorCommandsCsv, BadNumbers) {
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,4\n0.5,1,x,3,4\n"), "cmds.csv:3:7: expected a non-negative rotor speed, got \"x\"");
  EXPECT_EQ(error_of(kHeader + "0,1,,3,4\n"), "cmds.csv:2:5: expected a non-negative rotor speed, got nothing");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,0x10\n"), "cmds.csv:2:9: expected a non-negative rotor speed, got \"0x10\"");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,1 000\n"), "cmds.csv:2:9: expected a non-negative rotor speed, got \"1 000\"");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,\"4\"\n"), "cmds.csv:2:9: expected a non-negative rotor speed, got \"\\\"4\\\"\"");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,+-4\n"), "cmds.csv:2:9: expected a non-negative rotor speed, got \"+-4\"");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,inf\n"),
            "cmds.csv:2:9: expected a non-negative rotor speed, got \"inf\" (numbers must be finite)");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,nan\n"),
            "cmds.csv:2:9: expected a non-negative rotor speed, got \"nan\" (numbers must be finite)");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,1e999\n"),
            "cmds.csv:2:9: expected a non-negative rotor speed, got \"1e999\" (beyond the range of a double)");
  EXPECT_EQ(error_of(kHeader + "now,1,2,3,4\n"), "cmds.csv:2:1: expected a time in seconds, got \"now\"");
  EXPECT_EQ(error_of(kHeader + " 1,5 ,2,3,4\n0,0,0,0,0,0\n"),
            "cmds.csv:3:11: expected 5 values (t and 4 rotor speeds), got 6");  // row 2 was fine
}

TEST(RotorCommandsCsv, NegativeSpeed) {
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,4\n1,1,2,-3,4\n"), "cmds.csv:3:7: expected a non-negative rotor speed, got -3");
  EXPECT_EQ(error_of(kHeader + "0, -1e-9 ,2,3,4\n"), "cmds.csv:2:4: expected a non-negative rotor speed, got -1e-9");
}

TEST(RotorCommandsCsv, TimesStartAtZeroOrLaterAndIncreaseStrictly) {
  EXPECT_EQ(error_of(kHeader + "-0.5,1,2,3,4\n"), "cmds.csv:2:1: expected a non-negative time, got -0.5");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,4\n1,1,2,3,4\n0.5,1,2,3,4\n"),
            "cmds.csv:4:1: expected a time after the previous row's 1 s, got 0.5");
  EXPECT_EQ(error_of(kHeader + "0,1,2,3,4\n# same time again\n  0.0,1,2,3,4\n"),
            "cmds.csv:4:3: expected a time after the previous row's 0 s, got 0.0");
  EXPECT_EQ(error_of(kHeader + "0.25,1,2,3,4\n-1,1,2,3,4\n"),
            "cmds.csv:3:1: expected a time after the previous row's 0.25 s, got -1");
}

// ---- the file as a whole ----

TEST(RotorCommandsCsv, NoDataRows) {
  EXPECT_EQ(error_of(kHeader), "cmds.csv: no data rows");
  EXPECT_EQ(error_of(kHeader + "# nothing yet\n\n"), "cmds.csv: no data rows");
}

TEST(RotorCommandsCsv, EmptyFile) {
  const std::string empty = "cmds.csv: the file is empty: expected a header line (t, then 4 rotor columns) and data rows";
  EXPECT_EQ(error_of(""), empty);
  EXPECT_EQ(error_of("\n\n# only comments\n   \n"), empty);
  EXPECT_EQ(error_of("\xEF\xBB\xBF"), empty);
}

TEST(RotorCommandsCsv, ErrorCarriesItsParts) {
  try {
    parse(kHeader + "0,1,2,x,4\n");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file, "cmds.csv");
    EXPECT_EQ(e.line, 2);
    EXPECT_EQ(e.column, 7);
    EXPECT_EQ(e.path, "");
    EXPECT_EQ(e.message, "expected a non-negative rotor speed, got \"x\"");
  }
}

// The message read_rotor_commands gives for the file at `path`, or "(no error)".
std::string file_error(const std::string& path) {
  try {
    read_rotor_commands(path, "as/written.csv", 4);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

// A fresh folder of its own, removed at the end of the test.
struct Scratch {
  fs::path path = fs::temp_directory_path() / ("ftasim_csv_test_" + std::to_string(::getpid()));
  Scratch() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Scratch() { fs::remove_all(path); }
};

TEST(RotorCommandsCsv, MissingFileOrFolder) {
  const std::string missing = (fs::temp_directory_path() / "ftasim_no_such_dir_xyz" / "none.csv").string();
  EXPECT_EQ(file_error(missing), missing + ": cannot open file: No such file or directory");
  const std::string folder = fs::temp_directory_path().string();
  EXPECT_EQ(file_error(folder), folder + ": is a folder, not a file");
}

TEST(RotorCommandsCsv, DevicesAreRefusedBeforeTheyAreRead) {
  // /dev/zero and /dev/urandom never end: read, they would fill the memory.
  EXPECT_EQ(file_error("/dev/zero"), "/dev/zero: is a character device, not a regular file");
  EXPECT_EQ(file_error("/dev/urandom"), "/dev/urandom: is a character device, not a regular file");
}

TEST(RotorCommandsCsv, AFifoIsRefusedWithoutBlocking) {
  Scratch dir;
  const fs::path fifo = dir.path / "cmds.csv";
  testing::make_fifo(fifo);
  EXPECT_EQ(testing::within_seconds(fifo, [&] { return file_error(fifo.string()); }),
            fifo.string() + ": is a FIFO, not a regular file");
}

TEST(RotorCommandsCsv, AFileOverTheCapIsRefused) {
  Scratch dir;
  const fs::path big = dir.path / "big.csv";
  testing::make_sparse_file(big, engine::kMaxCsvBytes + (1u << 20));
  EXPECT_EQ(file_error(big.string()), big.string() + ": is 68157440 bytes (65.0 MiB), more than the 67108864 bytes (64.0 MiB) a rotor-commands CSV may be");
  // At the cap it is read (and then judged as a CSV: a file of NUL bytes has no "t" header).
  testing::make_sparse_file(big, engine::kMaxCsvBytes);
  EXPECT_EQ(file_error(big.string()).rfind(big.string() + ":1:1: expected a header line", 0), 0u);
}

TEST(RotorCommandsCsv, FileProblemWords) {
  EXPECT_EQ((FileProblem{"cannot open file: No such file or directory"}).words(),
            "cannot open file: No such file or directory");
  EXPECT_EQ((FileProblem{"cannot read file: Input/output error"}).words("a b.csv"),
            "cannot read file \"a b.csv\": Input/output error");
  EXPECT_EQ((FileProblem{"is a FIFO, not a regular file"}).words("a.csv"), "\"a.csv\" is a FIFO, not a regular file");
  std::string text = "unchanged";
  const auto problem = read_file_text((fs::temp_directory_path() / "ftasim_no_such_dir_xyz" / "x").string(), text,
                                      engine::kMaxCsvBytes, "a rotor-commands CSV");
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->reason, "cannot open file: No such file or directory");
  EXPECT_EQ(text, "unchanged");
}

TEST(RotorCommandsCsv, CrOnlyLineEndsAreRefused) {
  EXPECT_EQ(error_of("t,w0,w1,w2,w3\r0,1,2,3,4\r"), "cmds.csv:1:14: line ends are CR only: use LF or CRLF");
  EXPECT_EQ(parse("t,w0,w1,w2,w3\r\n0,1,2,3,4\r\n").t_s.size(), 1u);  // CRLF is fine
}

}  // namespace
}  // namespace ftasim::scenario
