#include "g2p/model/score.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "g2p/core/error.h"
#include "g2p/core/progress.h"
#include "g2p/model/net.h"

namespace g2p::model {

std::vector<ScoreBin> MakeScoreBins(const std::vector<double>& edges_s) {
  Require(!edges_s.empty(), "score: at least one bin edge is needed");
  for (size_t i = 0; i < edges_s.size(); ++i) {
    Require(std::isfinite(edges_s[i]), "score: bin edge {} is not finite", i);
    Require(i == 0 || edges_s[i] > edges_s[i - 1],
            "score: bin edges must increase, got {:g} after {:g}", edges_s[i],
            i ? edges_s[i - 1] : 0.0);
  }
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<ScoreBin> bins;
  bins.push_back({fmt::format("< {:g} s", edges_s.front()), -inf, edges_s.front()});
  for (size_t i = 1; i < edges_s.size(); ++i)
    bins.push_back({fmt::format("{:g}-{:g} s", edges_s[i - 1], edges_s[i]), edges_s[i - 1],
                    edges_s[i]});
  bins.push_back({fmt::format(">= {:g} s", edges_s.back()), edges_s.back(), inf});
  bins.push_back({"no onset", std::nan(""), std::nan("")});
  return bins;
}

size_t ScoreBinOf(const std::vector<double>& edges_s, double since_onset_s) {
  if (since_onset_s == data::kNoOnset) return edges_s.size() + 1;
  return size_t(std::upper_bound(edges_s.begin(), edges_s.end(), since_onset_s) - edges_s.begin());
}

CheckpointScore ScoreCheckpoint(const std::string& checkpoint, const data::WindowSource& source,
                                const ScoreOptions& options) {
  std::vector<ScoreBin> bins = MakeScoreBins(options.edges_s);
  Require(options.max_windows >= 0, "score: max_windows must be >= 0, got {}",
          options.max_windows);
  Require(options.batch_size > 0, "score: batch_size must be positive, got {}",
          options.batch_size);
  Require(source.size() > 0, "score: no windows to score");
  TuneMalloc();
  at::globalContext().setFlushDenormal(true);
  torch::set_num_threads(std::max(1, options.threads));
  const data::WindowShape s = source.shape();
  LoadedCheckpoint loaded = LoadCheckpoint(checkpoint);
  const NetConfig& net = loaded.info.net;
  Require(net.k == s.k && net.l == s.l && net.image_size == s.image_size &&
              net.grid_size == s.grid_size,
          "checkpoint '{}' is for k {}, l {}, images {}, grids {}; the windows have k {}, l {}, "
          "images {}, grids {}",
          checkpoint, net.k, net.l, net.image_size, net.grid_size, s.k, s.l, s.image_size,
          s.grid_size);

  const int64_t n = options.max_windows > 0 ? std::min(source.size(), options.max_windows)
                                            : source.size();
  std::vector<int64_t> indices;
  indices.reserve(size_t(n));
  for (int64_t i = 0; i < n; ++i) indices.push_back(i * source.size() / n);

  CheckpointScore out;
  out.checkpoint = checkpoint;
  out.blind = net.blind;
  std::vector<std::array<double, 2>> sums(bins.size(), {0.0, 0.0});
  std::array<double, 2> total = {0.0, 0.0};
  std::optional<Progress> progress;
  if (options.show_progress) progress.emplace("score", n, "windows");
  const size_t chunk = size_t(options.batch_size) * 16;  // progress granularity
  for (size_t start = 0; start < indices.size(); start += chunk) {
    const std::vector<int64_t> part(indices.begin() + long(start),
                                    indices.begin() + long(std::min(indices.size(), start + chunk)));
    const auto l2 = WindowL2(*loaded.net, source, part, options.batch_size);
    for (size_t j = 0; j < part.size(); ++j) {
      const size_t b = ScoreBinOf(options.edges_s, source.SinceOnset(part[j]));
      for (int a = 0; a < 2; ++a) {
        sums[b][a] += l2[j][a];
        total[a] += l2[j][a];
      }
      ++bins[b].windows;
    }
    if (progress) progress->Update(int64_t(start + part.size()));
  }
  if (progress) progress->Finish();
  for (size_t b = 0; b < bins.size(); ++b) {
    const double w = double(bins[b].windows);
    bins[b].mean_l2_x = w > 0 ? sums[b][0] / w : std::nan("");
    bins[b].mean_l2_y = w > 0 ? sums[b][1] / w : std::nan("");
    bins[b].mean_l2 = bins[b].mean_l2_x + bins[b].mean_l2_y;
  }
  if (bins.back().windows == 0) bins.pop_back();
  out.windows = n;
  out.mean_l2_x = total[0] / double(n);
  out.mean_l2_y = total[1] / double(n);
  out.mean_l2 = out.mean_l2_x + out.mean_l2_y;
  out.bins = std::move(bins);
  return out;
}

}  // namespace g2p::model
