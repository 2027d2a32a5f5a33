// Offscreen rendering of large density clouds (100,000 and 1,000,000 points) under Mesa:
// building the scene, the first frame (uploading the points), and frames after it (the camera
// turning, as in the view), for the mapper the scene uses and the alternatives it was chosen over.
// Needs X: run under xvfb-run -a -s "-screen 0 1280x1024x24".
#include <benchmark/benchmark.h>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkPointGaussianMapper.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <cmath>
#include <map>

#include "model/Random.h"
#include "sim/ToolModel.h"
#include "widgets/OffscreenRenderer.h"
#include "widgets/Scene.h"

using namespace actuate;

namespace {

const SceneContent& content(std::size_t n) {
  static std::map<std::size_t, SceneContent> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  SceneContent c;
  SamplingOptions sampling;
  sampling.count = n;
  c.model = sampleSurface(makeDrill().mesh, sampling);
  Random rng(3);
  for (std::size_t i = 0; i < n; ++i)
    c.F.push_back(rng.uniform(0, 1) < 0.3 ? std::nanf("") : static_cast<float>(rng.uniform(0, 1)));
  for (int i = 0; i < 300; ++i) c.T.push_back(c.model.points[rng.index(n)]);
  return cache.emplace(n, std::move(c)).first->second;
}

void BM_SceneBuild(benchmark::State& state) {
  const SceneContent& c = content(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    Scene scene;
    scene.setContent(c);
    benchmark::DoNotOptimize(scene.renderer());
  }
}
BENCHMARK(BM_SceneBuild)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// The first frame of a new scene: VTK uploads the points and colours to the GPU.
void BM_FirstFrame(benchmark::State& state) {
  const SceneContent& c = content(static_cast<std::size_t>(state.range(0)));
  OffscreenRenderer renderer(1600, 1200);
  for (auto _ : state) {
    state.PauseTiming();
    Scene scene;
    scene.setContent(c);
    scene.resetCamera("iso", 4.0 / 3.0);
    state.ResumeTiming();
    renderer.renderFrame(scene);
  }
}
BENCHMARK(BM_FirstFrame)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// Frames of a turning camera. mode 0: the scene's vtkPolyDataMapper with square points;
// 1: the same drawn as spheres (RenderPointsAsSpheres); 2: vtkPointGaussianMapper splats.
void BM_Frame(benchmark::State& state) {
  const SceneContent& c = content(static_cast<std::size_t>(state.range(0)));
  const int mode = static_cast<int>(state.range(1));
  Scene scene;
  scene.setContent(c);
  scene.resetCamera("iso", 4.0 / 3.0);
  vtkRenderer* ren = scene.renderer();
  vtkActor* model = nullptr;
  auto* actors = ren->GetActors();
  actors->InitTraversal();
  while (vtkActor* a = actors->GetNextActor())
    if (auto* m = vtkPolyDataMapper::SafeDownCast(a->GetMapper()))
      if (auto* in = m->GetInput(); in && in->GetNumberOfPoints() == static_cast<vtkIdType>(c.model.size()))
        model = a;
  if (!model) {
    state.SkipWithError("model actor not found");
    return;
  }
  if (mode == 1) model->GetProperty()->SetRenderPointsAsSpheres(true);
  if (mode == 2) {
    auto gaussian = vtkSmartPointer<vtkPointGaussianMapper>::New();
    gaussian->SetInputData(vtkPolyDataMapper::SafeDownCast(model->GetMapper())->GetInput());
    gaussian->SetColorModeToDirectScalars();
    gaussian->SetScaleFactor(0.0015);  // ~ the points' spacing at 100k on the drill
    gaussian->EmissiveOff();
    model->SetMapper(gaussian);
  }
  OffscreenRenderer renderer(1600, 1200);
  renderer.renderFrame(scene);  // upload outside the timing
  for (auto _ : state) {
    ren->GetActiveCamera()->Azimuth(3.0);
    renderer.renderFrame(scene);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Frame)
    ->ArgsProduct({{100000, 1000000}, {0, 1, 2}})
    ->ArgNames({"points", "mode"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A full snapshot: scene, first frame, read-back, PNG.
void BM_Snapshot(benchmark::State& state) {
  const SceneContent& c = content(static_cast<std::size_t>(state.range(0)));
  OffscreenRenderer renderer(1600, 1200);
  for (auto _ : state) {
    Scene scene;
    scene.setContent(c);
    scene.resetCamera("iso", 4.0 / 3.0);
    benchmark::DoNotOptimize(renderer.render(scene).rgb.data());
  }
}
BENCHMARK(BM_Snapshot)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
