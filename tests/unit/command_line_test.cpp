// The picture words of `boldray render`, parsed again and again by one parser (the web page's
// way) and once each by a fresh one: the same options.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"

namespace boldray::frontend {
namespace {

using Words = std::vector<std::string>;

void expectSame(const PictureOptions& a, const PictureOptions& b) {
  EXPECT_EQ(a.view.view.azimuthDeg, b.view.view.azimuthDeg);
  EXPECT_EQ(a.view.view.elevationDeg, b.view.view.elevationDeg);
  EXPECT_EQ(a.view.view.zoom, b.view.view.zoom);
  EXPECT_EQ(a.view.size, b.view.size);
  EXPECT_EQ(a.view.clipPlanes, b.view.clipPlanes);
  EXPECT_EQ(a.view.panMm, b.view.panMm);
  EXPECT_EQ(a.appearance.shading, b.appearance.shading);
  EXPECT_EQ(a.appearance.functionalColormap, b.appearance.functionalColormap);
  EXPECT_EQ(a.shot.time, b.shot.time);
  EXPECT_EQ(a.shot.mode, b.shot.mode);
}

TEST(CommandLine, AParserUsedAgainKeepsNothingOfTheWordsBefore) {
  PictureWordsParser parser;
  const Words first = {"--azimuth",  "30",     "--clip", "1,0,0,5",     "--shading",
                       "--time",     "4",      "--pan",  "3,4",         "--mode",
                       "functional", "--size", "64x48",  "--func-cmap", "hot"};
  const PictureOptions once = parser.parse(first);
  EXPECT_EQ(once.view.view.azimuthDeg, 30);
  ASSERT_EQ(once.view.clipPlanes.size(), 1u);
  EXPECT_TRUE(once.appearance.shading);
  EXPECT_EQ(once.shot.time, 4.0);
  expectSame(once, parsePictureWords(first));

  const Words second = {"--elevation", "10"};
  const PictureOptions again = parser.parse(second);
  EXPECT_EQ(again.view.view.elevationDeg, 10);
  EXPECT_EQ(again.view.view.azimuthDeg, 0);
  EXPECT_TRUE(again.view.clipPlanes.empty());
  EXPECT_FALSE(again.appearance.shading);
  EXPECT_FALSE(again.shot.time.has_value());
  expectSame(again, parsePictureWords(second));
}

TEST(CommandLine, AParserThatRefusedAWordParsesTheNextWordsWhole) {
  PictureWordsParser parser;
  try {
    parser.parse({"--azimuth", "30", "--elevation", "95"});
    ADD_FAILURE() << "took an elevation above 89.9";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--elevation"), std::string::npos) << e.what();
  }
  const Words next = {"--zoom", "2"};
  const PictureOptions o = parser.parse(next);
  EXPECT_EQ(o.view.view.zoom, 2);
  EXPECT_EQ(o.view.view.azimuthDeg, 0);
  expectSame(o, parsePictureWords(next));
}

}  // namespace
}  // namespace boldray::frontend
