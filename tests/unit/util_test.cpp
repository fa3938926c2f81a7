// Running other programs and the temporary names outputs are written under.

#include <gtest/gtest.h>

#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"
#include "boldray/util/process.h"

namespace boldray {
namespace {

TEST(Util, RunProgramGivesTheExitStatusAndNamesAProgramItCannotStart) {
  EXPECT_EQ(runProgram({"sh", "-c", "exit 3"}), 3);
  EXPECT_EQ(runProgram({"sh", "-c", "echo quiet; echo quieter >&2"}, /*quiet=*/true), 0);
  EXPECT_EQ(runProgram({"sh", "-c", "kill -TERM $$"}), 128);  // ended by a signal
  try {
    runProgram({"boldray-no-such-program"});
    ADD_FAILURE() << "started a program that does not exist";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("boldray-no-such-program"), std::string::npos) << e.what();
  }
}

TEST(Util, EveryPartialNameIsRecognizedAndNoFinalOne) {
  for (const bool perProcess : {false, true}) {
    const std::string partial = io::partialPath("run/sub-01_bold.mp4", perProcess);
    EXPECT_NE(partial, "run/sub-01_bold.mp4");
    EXPECT_TRUE(io::isPartialName(partial.substr(partial.find('/') + 1)));
    if (perProcess) {  // a movie's frames folder, and the file encoded beside it
      EXPECT_TRUE(io::isPartialName(partial.substr(partial.find('/') + 1) + ".mp4"));
    }
  }
  for (const char* name :
       {"sub-01_bold.mp4", "report.html", "party.png", "sub-01_part-mag_bold.nii.gz"})
    EXPECT_FALSE(io::isPartialName(name)) << name;
}

}  // namespace
}  // namespace boldray
