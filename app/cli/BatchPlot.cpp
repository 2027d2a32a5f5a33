#include "app/cli/BatchPlot.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <numeric>

#include "model/Error.h"
#include "widgets/OffscreenRenderer.h"

namespace actuate {

void renderLinePlot(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                    std::vector<PlotSeries> series, const std::filesystem::path& png, int width,
                    int height, const std::vector<std::string>& xCategories) {
  requireDisplay();  // VTK aborts without one
  // Colour-blind-safe (Okabe-Ito), cycled.
  static const unsigned char colors[][3] = {{0, 114, 178},  {230, 159, 0}, {0, 158, 115},
                                            {204, 121, 167}, {86, 180, 233}, {213, 94, 0},
                                            {240, 228, 66},  {0, 0, 0}};
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(width, height);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(title);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(xLabel);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(yLabel);
  chart->SetShowLegend(series.size() > 1);
  const bool categorical = !xCategories.empty();
  if (categorical) {
    vtkAxis* axis = chart->GetAxis(vtkAxis::BOTTOM);
    vtkNew<vtkDoubleArray> positions;
    vtkNew<vtkStringArray> labels;
    for (std::size_t i = 0; i < xCategories.size(); ++i) {
      positions->InsertNextValue(static_cast<double>(i));
      labels->InsertNextValue(xCategories[i]);
    }
    axis->SetCustomTickPositions(positions, labels);
    // Half a category of margin each side, so the outer markers are not on the frame.
    axis->SetBehavior(vtkAxis::FIXED);
    axis->SetRange(-0.5, static_cast<double>(xCategories.size()) - 0.5);
  }
  std::vector<vtkSmartPointer<vtkTable>> tables;  // the plots hold them by reference
  for (std::size_t s = 0; s < series.size(); ++s) {
    PlotSeries& ps = series[s];
    std::vector<std::size_t> order(ps.x.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return ps.x[a] < ps.x[b]; });
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x, y;
    x->SetName(xLabel.c_str());
    y->SetName(ps.name.c_str());
    for (std::size_t i : order) {
      x->InsertNextValue(ps.x[i]);
      y->InsertNextValue(ps.y[i]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    tables.push_back(table);
    vtkPlot* line = chart->AddPlot(categorical ? vtkChart::POINTS : vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    const unsigned char* c = colors[s % (sizeof colors / sizeof colors[0])];
    line->SetColor(c[0], c[1], c[2], 255);
    line->SetWidth(2.0);
    if (auto* points = vtkPlotPoints::SafeDownCast(line)) points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
  }
  window->Render();
  Image image;
  image.width = width;
  image.height = height;
  vtkNew<vtkUnsignedCharArray> pixels;
  if (window->GetRGBACharPixelData(0, 0, width - 1, height - 1, 0, pixels) == 0)
    throw Error("the plot could not be read back");
  image.rgb.resize(3 * static_cast<std::size_t>(width) * height);
  const auto* in = pixels->GetPointer(0);
  for (int yy = 0; yy < height; ++yy)
    for (int xx = 0; xx < width; ++xx) {
      const std::size_t src = 4 * (static_cast<std::size_t>(height - 1 - yy) * width + xx);
      const std::size_t dst = 3 * (static_cast<std::size_t>(yy) * width + xx);
      for (int k = 0; k < 3; ++k) image.rgb[dst + k] = in[src + k];
    }
  writePng(image, png);
}

}  // namespace actuate
