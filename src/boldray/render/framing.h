#pragma once
// What the default view frames: the part of a volume that can show, not its whole grid (a T1
// grid holds much air around the head; MRIcroGL and NiiVue fill the view with the head).

#include "boldray/appearance/transfer_function.h"
#include "boldray/util/math.h"
#include "boldray/volume/macrocell_grid.h"
#include "boldray/volume/volume.h"

namespace boldray {

/// A sphere in world space, mm.
struct SphereWorld {
  Vec3 centreWorld;
  double radiusMm = 0;
};

/// The sphere around the cells of `cells` whose values reach into `window`: centred on their
/// voxel box, through the farthest corner of any such cell (cell-sized, so rounded outward).
/// It does not depend on the view direction, so a turning camera keeps its distance. The
/// sphere around the grid's whole box when no cell can show.
SphereWorld visibleSphereWorld(const Grid& grid, const MacrocellGrid& cells, const Window& window);

}  // namespace boldray
