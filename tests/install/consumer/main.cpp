// consumer ANAT COLORMAP OUT.png: one structural picture through the library API, as
// `boldray render --anat ANAT --cmap COLORMAP --size 96x80 --azimuth 30 --elevation 10` draws it.

#include <boldray/boldray.h>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  using namespace boldray;
  if (argc != 4) {
    std::fprintf(stderr, "usage: consumer ANAT COLORMAP OUT.png\n");
    return 2;
  }
  try {
    engine::LoadOptions load;
    load.anatPath = argv[1];
    const auto study = engine::Study::load(load);
    engine::AppearanceOptions look;
    look.anatomyColormap = argv[2];
    const auto resources = study->makeScene(look, 0);
    engine::ViewOptions options;
    options.width = 96;
    options.height = 80;
    options.azimuthDeg = 30;
    options.elevationDeg = 10;
    const engine::View view =
        engine::makeView(options, *study, resources->scene, RenderMode::Structural);
    const auto renderer = engine::makeRenderer("fast");
    renderer->setScene(resources->scene, SceneChange::All);
    Frame frame(view.width, view.height);
    renderer->render(view.camera, view.params, frame);
    io::writePng(argv[3], toRgb8(frame));
    std::printf("boldray %s: %s\n", version(), argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
