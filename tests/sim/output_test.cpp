// The SVG plot and the CSV trace: what they contain, and that the same input
// gives the same bytes.
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <thread>

#include "sim_test_util.h"
#include "simulator/svg.h"
#include "simulator/trace.h"
#include "tests/common/temp_dir.h"

namespace ilmr::sim {
namespace {

using testing::BundledWorld;

TEST(Svg, DrawsWorldPathsScaleBarAndLegend) {
  const World w = BundledWorld("office");
  SvgPlot plot("turn(d=90,c=0.6) <moro>");
  plot.SetWorld(w);
  plot.AddReference({{0, 0}, {1, 0}, {2, 1}}, "turn reference");
  plot.AddTrajectory({{0, 0}, {1, 0.01}, {2, 1.02}});
  plot.AddMarker({2, 1}, "goal");
  const std::string svg = plot.Render();
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("&lt;moro&gt;"), std::string::npos);  // escaped title
  EXPECT_NE(svg.find("turn reference"), std::string::npos);
  EXPECT_NE(svg.find("driven"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray=\"6 4\""), std::string::npos);
  EXPECT_NE(svg.find(" m</text>"), std::string::npos);  // scale bar label
  size_t lines = 0;
  for (size_t p = svg.find("stroke=\"#444\""); p != std::string::npos;
       p = svg.find("stroke=\"#444\"", p + 1))
    ++lines;
  EXPECT_EQ(lines, w.walls.size());
  EXPECT_EQ(svg, plot.Render());
}

// A box the robot took is drawn as a dashed outline labelled "taken"; one it
// left elsewhere is drawn where it stands; without the end state every box
// of the world is drawn where it stood.
TEST(Svg, ABoxTakenIsAnOutlineAndABoxLeftIsDrawnWhereItStands) {
  const World w = BundledWorld("boxroom");
  ASSERT_EQ(w.boxes.size(), 2u);
  SvgPlot before;
  before.SetWorld(w);
  EXPECT_EQ(before.Render().find("taken"), std::string::npos);
  SvgPlot after;
  after.SetWorld(w);
  Rect left = w.boxes[0];
  left.center = {-3, 2};
  after.SetBoxesAtEnd({w.boxes[1], left});
  const std::string svg = after.Render();
  size_t taken = 0, filled = 0;
  for (size_t p = svg.find(">taken<"); p != std::string::npos; p = svg.find(">taken<", p + 1))
    ++taken;
  for (size_t p = svg.find("fill=\"#c8b08a\""); p != std::string::npos;
       p = svg.find("fill=\"#c8b08a\"", p + 1))
    ++filled;
  EXPECT_EQ(taken, 1u);
  EXPECT_EQ(filled, 2u);  // the box still standing and the one left at (−3, 2)
  EXPECT_NE(svg.find("stroke-dasharray=\"3 3\""), std::string::npos);
}

TEST(Svg, SavesAndReportsUnwritablePaths) {
  SvgPlot plot;
  plot.AddTrajectory({{0, 0}, {1, 1}});
  const test::TempDir dir("ilmr-svg");
  auto ok = plot.Save(dir.File("plot.svg"));
  ASSERT_TRUE(ok) << ok.error();
  EXPECT_EQ(*ok, plot.Render().size());
  auto bad = plot.Save("/nonexistent-dir/x.svg");
  EXPECT_FALSE(bad);
  EXPECT_NE(bad.error().find("/nonexistent-dir/x.svg"), std::string::npos);
}

TEST(Trace, HeaderAndRows) {
  std::ostringstream out;
  TraceWriter t(out, {"ref_x", "ref_y", "deviation"});
  const double extra[] = {1.5, std::nan(""), 0.02};
  t.Row(0.1, {1, 2, 3.141592653589793 / 2}, 0.3, 0.25, extra);
  t.Row(0.2, {1, 2, 0}, 0.3, 0.25);
  EXPECT_EQ(out.str(),
            "t,x,y,h,v,curvature,ref_x,ref_y,deviation\n"
            "0.100,1.0000,2.0000,90.000,0.3000,0.25000,1.5000,,0.0200\n"
            "0.200,1.0000,2.0000,0.000,0.3000,0.25000,,,\n");
  EXPECT_EQ(t.Rows(), 2u);
}

}  // namespace
}  // namespace ilmr::sim
