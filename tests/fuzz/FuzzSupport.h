#pragma once
// Shared by the fuzz targets (tests/fuzz/fuzz_*.cpp). Every target feeds its input to the real
// reader through a file, as a user's file would reach it: the readers take paths, and what they
// do before parsing (size checks, format sniffing) is part of what is fuzzed.
//
// A target is one LLVMFuzzerTestOneInput. It is linked either with libFuzzer (clang,
// -fsanitize=fuzzer: the fuzz preset) or with ReplayMain.cpp (any compiler), which runs saved
// inputs: the seeds and the crash regressions in tests/fuzz/regressions/<target>/.
//
// A reader may refuse an input with actuate::FileError (or actuate::Error): that is the expected
// outcome for garbage. Anything else that escapes (another exception, a crash, a sanitizer report,
// an allocation over libFuzzer's -malloc_limit_mb, a hang over -timeout) is a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

namespace actuate::fuzz {

// A private folder for this process's files (under /dev/shm when it exists), removed at exit.
const std::filesystem::path& scratchDir();

// Writes the bytes to scratchDir()/name and returns the path.
std::filesystem::path writeInput(const std::string& name, const std::uint8_t* data,
                                 std::size_t size);

// A small simulated session (drill, 2 trials, low sample rates so that a read takes
// milliseconds), written once into scratchDir()/session. The session targets overwrite one of
// its files with the input and read the whole folder.
const std::filesystem::path& templateSession();

// Runs `read` on the input and lets only the refusals the readers promise pass.
void expectRefusalOrSuccess(const std::function<void()>& read);

// What expectRefusalOrSuccess saw: inputs read, refused, and refused because a third-party parser
// crashed in its child process (io/IsolatedRead.h). ReplayMain prints it.
struct Tally {
  long read = 0, refused = 0, parserCrashed = 0;
};
const Tally& tally();

// Seeds for each target, from the simulator's output: file name in the corpus -> bytes.
std::map<std::string, std::string> seedsFor(const std::string& target);

// The targets, by name (fuzz_<name>).
const char* const* targetNames();

}  // namespace actuate::fuzz
