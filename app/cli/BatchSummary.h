#pragma once
// The summary of a batch output folder (docs/batch.md): one row per result folder
// DIR/<session>/<label>/ that holds a finished result (its batch.json and report.json; hidden
// folders, temporary ones among them, are never read), written as summary.csv and summary.html.
// `batch` writes it at the end of a run and `batch --collect` from the folder alone, through the
// same function, so the two agree.
#include <filesystem>
#include <string>

namespace actuate {

struct SummaryFiles {
  std::size_t rows = 0;
  std::size_t plots = 0;  // PNG plots of the figures against a swept value (with rendering)
};

// Reads every finished result under `dir` and writes dir/summary.csv and dir/summary.html, each
// through a temporary file renamed into place. `plots`: draw the sweep plots (needs rendering
// and a display; ignored without). Throws Error.
SummaryFiles writeBatchSummary(const std::filesystem::path& dir, bool plots);

}  // namespace actuate
