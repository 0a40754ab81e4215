// What `eval detect` reports over many sequences: the CDnet measures per sequence and method, the means
// per category and per split (CDnet's rule: the mean of the per-sequence measures), as text, markdown,
// JSON, and a bar plot of F per sequence and method.
#pragma once
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "aquavis/cdnet.hpp"
#include "aquavis/detection_split.hpp"

namespace aquavis::cli {

struct DetectionScore {
  cdnet::Counts counts;
  double ms_per_frame = 0;  // the method's own time (the decode excluded)
};

struct SequenceScores {
  std::string name, category;
  std::optional<cdnet::Split> split;  // nullopt: outside the shared split
  int frames = 0, scored = 0;
  std::vector<DetectionScore> methods;  // in DetectionReport::methods order
  std::uint64_t mask_digest = 0;        // FNV-1a of aquavis's scored masks: equal digests, equal masks
};

struct DetectionReport {
  std::vector<std::string> methods;  // aquavis's first, then the anchors
  std::vector<SequenceScores> sequences;
  std::string setup;  // colour or grey, backend, the aquavis settings that differ from the defaults

  // Mean scores of method m over the sequences that `keep` selects.
  template <class Keep>
  cdnet::MeanScores mean(std::size_t m, Keep keep) const {
    std::vector<cdnet::Counts> c;
    for (const auto& s : sequences)
      if (keep(s)) c.push_back(s.methods[m].counts);
    return cdnet::mean_scores(c);
  }
  std::vector<std::string> categories() const;  // in first-seen order
};

void print_report(const DetectionReport& report);
std::string markdown(const DetectionReport& report);
nlohmann::json to_json(const DetectionReport& report);
// A PNG bar chart: F of every method, grouped by sequence, then the means per split.
void write_f_plot(const std::filesystem::path& png, const DetectionReport& report);

}  // namespace aquavis::cli
