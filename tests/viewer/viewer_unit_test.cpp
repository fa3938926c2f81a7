// The viewer's window-free parts: slice orientation (left is left), the readout's voxel lookup,
// camera gestures and the command line that reproduces a view.

#include <gtest/gtest.h>

#include "slices.h"
#include "view_state.h"

namespace boldray::viewer {
namespace {

// 10 × 12 × 8 voxels of 2 mm, RAS+ axes, origin at the box centre.
Grid rasGrid() {
  Mat4 worldFromVoxel = Mat4::scale({2, 2, 2});
  worldFromVoxel.m[0][3] = -9;
  worldFromVoxel.m[1][3] = -11;
  worldFromVoxel.m[2][3] = -7;
  return Grid::make({10, 12, 8}, worldFromVoxel);
}

TEST(Slices, NeurologicalAxialHasTheLeftOnTheLeftAndAnteriorUp) {
  const SlicePlane p = slicePlane(rasGrid(), SliceAxis::Axial, {1, 2, 3}, false);
  EXPECT_EQ(p.width, 10);
  EXPECT_EQ(p.height, 12);
  const Vec3 left = worldAtPixel(p, 0, 5), right = worldAtPixel(p, p.width - 1, 5);
  EXPECT_LT(left.x, right.x);    // RAS+: x grows to the patient's right
  EXPECT_DOUBLE_EQ(left.x, -9);  // the first voxel centre
  EXPECT_DOUBLE_EQ(right.x, 9);
  EXPECT_GT(worldAtPixel(p, 3, 0).y, worldAtPixel(p, 3, p.height - 1).y);  // anterior at the top
  EXPECT_DOUBLE_EQ(worldAtPixel(p, 3, 4).z, 3);                            // through the crosshair
  const auto letters = edgeLetters(p);
  EXPECT_EQ(std::string(letters.begin(), letters.end()), "LRAP");
}

TEST(Slices, RadiologicalSwapsLeftAndRightOnly) {
  const SlicePlane p = slicePlane(rasGrid(), SliceAxis::Axial, {}, true);
  EXPECT_GT(worldAtPixel(p, 0, 0).x, worldAtPixel(p, p.width - 1, 0).x);
  const auto letters = edgeLetters(p);
  EXPECT_EQ(std::string(letters.begin(), letters.end()), "RLAP");
  const auto coronal = edgeLetters(slicePlane(rasGrid(), SliceAxis::Coronal, {}, false));
  EXPECT_EQ(std::string(coronal.begin(), coronal.end()), "LRSI");
  const auto sagittal = edgeLetters(slicePlane(rasGrid(), SliceAxis::Sagittal, {}, false));
  EXPECT_EQ(std::string(sagittal.begin(), sagittal.end()), "APSI");
}

TEST(Slices, PixelOfWorldInvertsWorldAtPixel) {
  for (SliceAxis axis : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal}) {
    const SlicePlane p = slicePlane(rasGrid(), axis, {1, -2, 3}, false);
    const auto px = pixelOfWorld(p, worldAtPixel(p, 3.25, 4.5));
    EXPECT_NEAR(px[0], 3.25, 1e-12);
    EXPECT_NEAR(px[1], 4.5, 1e-12);
  }
}

TEST(Slices, LargeVolumesAreCappedInPixels) {
  const Grid big = Grid::make({1000, 500, 10}, Mat4::identity());
  const SlicePlane p = slicePlane(big, SliceAxis::Axial, {}, false, 256);
  EXPECT_EQ(p.width, 256);
  EXPECT_EQ(p.height, 128);
}

TEST(Slices, NearestVoxelRoundsAndRefusesOutside) {
  const Grid g = rasGrid();
  const auto v = nearestVoxel(g, {-9 + 2 * 3 + 0.9, -11 + 2 * 4 - 0.9, -7 + 2 * 5});
  ASSERT_TRUE(v);
  EXPECT_EQ(v->first, (std::array<std::int64_t, 3>{3, 4, 5}));
  EXPECT_EQ(v->second, 3 + 10 * (4 + 12 * 5));
  EXPECT_FALSE(nearestVoxel(g, {-9 - 1.1, 0, 0}));  // beyond the first voxel's half width
  EXPECT_FALSE(nearestVoxel(g, {0, 0, 100}));
}

TEST(Camera, DragsTurnAndPanByTheirPixels) {
  CameraControl c;
  c.azimuthDeg = 0;
  c.elevationDeg = 0;
  orbitByDrag(c, 100, -50);
  EXPECT_DOUBLE_EQ(c.azimuthDeg, 40);
  EXPECT_DOUBLE_EQ(c.elevationDeg, -20);
  orbitByDrag(c, 0, 1000);
  EXPECT_DOUBLE_EQ(c.elevationDeg, 89.9);  // clamped: never over the pole
  orbitByDrag(c, 400, 0);                  // 160 degrees more: wraps into (-180, 180]
  EXPECT_DOUBLE_EQ(c.azimuthDeg, -160);

  const Grid g = rasGrid();
  CameraControl p;
  const OrbitCamera camera = orbitCamera(p, {g.centreWorld(), 20}, 400, 300);
  panByDrag(p, camera, 300, 30, 0);
  // 300 pixels span 2·d·tan(fov/2)/zoom mm at the orbit centre.
  const double mmPerPixel =
      2 * camera.distanceMm / camera.zoom * std::tan(camera.fovYDeg * M_PI / 360) / 300;
  EXPECT_NEAR(p.panRightMm, -30 * mmPerPixel, 1e-9);
  zoomByWheel(p, 2);
  EXPECT_NEAR(p.zoom, CameraControl{}.zoom * 1.21, 1e-12);
}

TEST(ViewState, CommandLineQuotesPathsAndCarriesTheView) {
  Session s;
  s.load.anatPath = "/data/my brain's/T1.nii.gz";
  s.resources = std::make_unique<engine::SceneResources>();
  std::vector<Colormap> maps{Colormap("gray", {}), Colormap("red", {})};
  ViewSettings v;
  v.mode = RenderMode::Structural;
  v.window = {10, 250};
  v.stepVoxels = 0.5;
  v.opacityCorrection = false;
  v.anatomyColormap = 1;
  CameraControl c;
  c.azimuthDeg = 30;
  c.panRightMm = 4;
  const std::string line = renderCommandLine(s, v, c, maps, 640, 480);
  EXPECT_NE(line.find("--anat '/data/my brain'\\''s/T1.nii.gz'"), std::string::npos) << line;
  for (const char* part :
       {"--mode structural", "--window 10,250", "--size 640x480", "--azimuth 30", "--pan 4,0",
        "--step 0.5", "--no-opacity-correction", "--cmap red", "-o view.png"})
    EXPECT_NE(line.find(part), std::string::npos) << part << " in " << line;
  // What is render's default goes unsaid: the words parse back to the same options.
  for (const char* unsaid : {"--func", "--zoom", "--opacity ", "--elevation 0"})
    EXPECT_EQ(line.find(unsaid), std::string::npos) << unsaid << " in " << line;
}

}  // namespace
}  // namespace boldray::viewer
