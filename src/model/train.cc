#include "g2p/model/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <future>
#include <limits>
#include <map>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <unistd.h>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/gesture.h"
#include "g2p/core/log.h"
#include "g2p/core/output_guard.h"
#include "g2p/core/progress.h"
#include "g2p/core/rng.h"
#include "g2p/model/augment.h"
#include "g2p/model/net.h"
#include "data_parallel.h"

namespace g2p::model {

namespace {

constexpr const char* kMetricsHeader = "epoch,train_l2,val_l2,lr,seconds,val_l2_gesture";

std::atomic<bool> g_sigint{false};

extern "C" void OnSigint(int) {
  g_sigint.store(true);
  // a second Ctrl-C kills the process the usual way
  std::signal(SIGINT, SIG_DFL);
}

// installs the Ctrl-C handler for the lifetime of a training run
class SigintScope {
 public:
  explicit SigintScope(bool enabled) : enabled_(enabled) {
    g_sigint.store(false);
    if (enabled_) previous_ = std::signal(SIGINT, OnSigint);
  }
  ~SigintScope() {
    if (enabled_) std::signal(SIGINT, previous_);
  }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

 private:
  bool enabled_;
  void (*previous_)(int) = SIG_DFL;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// cosine decay from lr to lr * final_fraction over the epochs (epoch is 1-based)
double LearningRate(const TrainConfig& c, int epoch) {
  if (c.epochs <= 1 || c.lr_final_fraction >= 1.0) return c.lr;
  const double t = double(epoch - 1) / double(c.epochs - 1);
  return c.lr * (c.lr_final_fraction + (1 - c.lr_final_fraction) * 0.5 * (1 + std::cos(M_PI * t)));
}

// the demo-major order: the pool's demos in a seeded order, `group` demos at a time, the pool
// entries of each group shuffled together; as many passes as `count` needs
std::vector<int64_t> DemoMajorOrder(uint64_t seed, int epoch, const data::WindowSource& source,
                                    const std::vector<int64_t>& pool, int64_t count, int group) {
  Rng rng = Rng::Stream(seed, "model.demo_order", uint64_t(epoch));
  std::map<int64_t, std::vector<int64_t>> by_demo;
  for (int64_t w : pool) by_demo[source.DemoOf(w)].push_back(w);
  std::vector<const std::vector<int64_t>*> demos;
  for (const auto& [d, windows] : by_demo) demos.push_back(&windows);
  std::vector<int64_t> order;
  order.reserve(size_t(count));
  while (int64_t(order.size()) < count) {
    rng.Shuffle(demos.begin(), demos.end());
    for (size_t g = 0; g < demos.size() && int64_t(order.size()) < count; g += size_t(group)) {
      std::vector<int64_t> buffer;
      for (size_t d = g; d < std::min(demos.size(), g + size_t(group)); ++d)
        buffer.insert(buffer.end(), demos[d]->begin(), demos[d]->end());
      rng.Shuffle(buffer.begin(), buffer.end());
      for (size_t i = 0; i < buffer.size() && int64_t(order.size()) < count; ++i)
        order.push_back(buffer[i]);
    }
  }
  return order;
}

// the epoch's window order: seeded permutations of the pool, as many as needed
std::vector<int64_t> EpochOrder(uint64_t seed, int epoch, const std::vector<int64_t>& pool,
                                int64_t count) {
  Rng rng = Rng::Stream(seed, "model.batch_order", uint64_t(epoch));
  std::vector<int64_t> perm(pool.size());
  std::vector<int64_t> order;
  order.reserve(size_t(count));
  while (int64_t(order.size()) < count) {
    std::copy(pool.begin(), pool.end(), perm.begin());
    rng.Shuffle(perm.begin(), perm.end());
    for (size_t i = 0; i < perm.size() && int64_t(order.size()) < count; ++i)
      order.push_back(perm[i]);
  }
  return order;
}

struct ValidationL2 {
  double all = 0;                   // mean per-window L2 over every scored window
  double gesture = std::nan("");    // ... over the gesture-phase windows among them
};

// the per-window L2 sums of `net` over the windows `indices`: {sum, count, gesture-phase sum,
// gesture-phase count}
std::vector<double> ValidationSums(Gesture2PathNetImpl& net, const data::WindowSource& source,
                                   const std::vector<int64_t>& indices, int batch_size,
                                   const TrainConfig& config) {
  const std::vector<std::array<double, 2>> l2 = WindowL2(net, source, indices, batch_size);
  double sum = 0, sum_gesture = 0;
  int64_t n_gesture = 0;
  for (size_t j = 0; j < indices.size(); ++j) {
    const double window_l2 = l2[j][0] + l2[j][1];
    sum += window_l2;
    if (InGesturePhase(source, indices[j], config)) {
      sum_gesture += window_l2;
      ++n_gesture;
    }
  }
  return {sum, double(indices.size()), sum_gesture, double(n_gesture)};
}

ValidationL2 ValidationMeans(const std::vector<double>& sums) {
  ValidationL2 out;
  out.all = sums[0] / sums[1];
  if (sums[3] > 0) out.gesture = sums[2] / sums[3];
  return out;
}

nlohmann::json HistoryToJson(const std::vector<EpochMetrics>& history, int best_epoch) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& m : history) {
    const nlohmann::json gesture =
        std::isnan(m.val_l2_gesture) ? nlohmann::json() : nlohmann::json(m.val_l2_gesture);
    rows.push_back({m.epoch, m.train_l2, m.val_l2, m.lr, m.seconds, gesture});
  }
  return {{"history", rows}, {"best_epoch", best_epoch}};
}

std::vector<EpochMetrics> HistoryFromJson(const std::string& text, const std::string& path,
                                          int* best_epoch) {
  std::vector<EpochMetrics> history;
  try {
    const auto j = nlohmann::json::parse(text);
    for (const auto& r : j.at("history")) {
      EpochMetrics m{r.at(0).get<int>(), r.at(1).get<double>(), r.at(2).get<double>(),
                     r.at(3).get<double>(), r.at(4).get<double>()};
      if (r.size() > 5 && r.at(5).is_number()) m.val_l2_gesture = r.at(5).get<double>();
      history.push_back(m);
    }
    *best_epoch = j.at("best_epoch").get<int>();
  } catch (const std::exception& e) {
    Fail("checkpoint '{}' has an unreadable training history: {}", path, e.what());
  }
  return history;
}

void WriteMetricsCsv(const std::vector<EpochMetrics>& history, const std::string& path) {
  std::string text = std::string(kMetricsHeader) + "\n";
  for (const auto& m : history) {
    const std::string gesture =
        std::isnan(m.val_l2_gesture) ? "" : fmt::format("{:.9g}", m.val_l2_gesture);
    text += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.3f},{}\n", m.epoch, m.train_l2, m.val_l2, m.lr,
                        m.seconds, gesture);
  }
  WriteFileAtomic(path, text);
}

}  // namespace

std::vector<int64_t> EpochWindowOrder(const TrainConfig& config, const data::WindowSource& source,
                                      const std::vector<int64_t>& pool, int epoch, int64_t count) {
  return config.shuffle_demos > 0
             ? DemoMajorOrder(config.seed, epoch, source, pool, count, config.shuffle_demos)
             : EpochOrder(config.seed, epoch, pool, count);
}

// train.color_jitter: one gain and one pull toward grey per window, seeded by (seed, epoch, batch)
static void JitterBatchColors(const TrainConfig& c, int epoch, int64_t batch_index, Batch* batch) {
  Rng rng = Rng::Stream(c.seed, "train.color_jitter", uint64_t(epoch) * 1000003u + uint64_t(batch_index));
  const int64_t b = batch->rgb.size(0);
  const size_t per = size_t(batch->rgb.numel() / std::max<int64_t>(1, b));
  uint8_t* data = batch->rgb.data_ptr<uint8_t>();
  for (int64_t i = 0; i < b; ++i) {
    const double gain = rng.Uniform(1.0 - c.color_jitter, 1.0 + c.color_jitter);
    const double grey = rng.Uniform(0.0, c.color_jitter);
    JitterColors(data + size_t(i) * per, per / 3, gain, grey);
  }
}

bool InGesturePhase(const data::WindowSource& source, int64_t index, const TrainConfig& c) {
  const double s = source.SinceOnset(index);
  return s != data::kNoOnset && s >= c.gesture_phase_s[0] && s <= c.gesture_phase_s[1];
}

// The sampling pool: every training window once, gesture-phase windows gesture_weight times;
// with balance_gestures each gesture's windows round(largest gesture count / its count) times,
// or with balance_exact exactly that many on average (the fraction spread by error diffusion
// over the gesture's windows in index order, so the pool stays deterministic).
// Logs how many windows are in the gesture phase (and the gesture weights when balancing).
std::vector<int64_t> SamplingPool(const data::WindowSource& source, const TrainConfig& c) {
  std::map<std::string, int64_t> count;
  std::vector<std::string> gesture(c.balance_gestures ? size_t(source.size()) : 0);
  if (c.balance_gestures)
    for (int64_t i = 0; i < source.size(); ++i) ++count[gesture[size_t(i)] = source.GestureOf(i)];
  int64_t largest = 0;
  for (const auto& [g, n] : count) largest = std::max(largest, n);
  std::map<std::string, double> weight;
  for (const auto& [g, n] : count)
    weight[g] = c.balance_exact ? double(largest) / double(n)  // >= 1: largest >= n
                                : double(std::lround(double(largest) / double(n)));
  std::map<std::string, double> owed;  // balance_exact: copies due to each gesture, not yet given
  std::vector<int64_t> pool;
  pool.reserve(size_t(source.size()));
  int64_t phase = 0;
  for (int64_t i = 0; i < source.size(); ++i) {
    const bool in_phase = InGesturePhase(source, i, c);
    phase += in_phase;
    int copies = c.gesture_weight > 1 && in_phase ? c.gesture_weight : 1;
    if (c.balance_gestures) {
      const std::string& g = gesture[size_t(i)];
      double& due = owed[g];
      due += copies * weight[g];
      copies = int(std::floor(due + 0.5));
      due -= copies;
    }
    for (int j = 0; j < copies; ++j) pool.push_back(i);
  }
  log::info("gesture phase [{:g}, {:g}] s after the onset: {} of {} training windows (sampled x{})",
            c.gesture_phase_s[0], c.gesture_phase_s[1], phase, source.size(), c.gesture_weight);
  if (c.balance_gestures && count.size() > 1) {
    std::string text;
    for (const auto& [g, n] : count)
      text += fmt::format("{}{} {} windows x{:.3g}", text.empty() ? "" : ", ", g.empty() ? "?" : g,
                          n, weight[g]);
    log::info("balanced gestures: {}", text);
  }
  return pool;
}

std::vector<EpochMetrics> ReadMetricsCsv(const std::string& path) {
  const std::string text = ReadFile(path);
  std::vector<EpochMetrics> rows;
  size_t pos = text.find('\n');
  const std::string header = pos == std::string::npos ? text : text.substr(0, pos);
  // files from before the gesture-phase column have the first five columns only
  const bool with_gesture = header == kMetricsHeader;
  Require(with_gesture || header == "epoch,train_l2,val_l2,lr,seconds",
          "'{}' is not a metrics.csv (bad header)", path);
  int line = 1;
  while (++line, pos + 1 < text.size()) {
    const size_t end = text.find('\n', pos + 1);
    const std::string row = text.substr(pos + 1, end - pos - 1);
    pos = end == std::string::npos ? text.size() : end;
    if (row.empty()) continue;
    EpochMetrics m;
    double gesture = 0;
    const int fields = std::sscanf(row.c_str(), "%d,%lf,%lf,%lf,%lf,%lf", &m.epoch, &m.train_l2,
                                   &m.val_l2, &m.lr, &m.seconds, &gesture);
    Require(fields >= 5, "{}:{}: expected {} comma-separated numbers", path, line,
            with_gesture ? "5 or 6" : "5");
    if (fields == 6) m.val_l2_gesture = gesture;
    rows.push_back(m);
  }
  return rows;
}

namespace {

// throws before any allocation when one batch's inputs (the raw bytes and their float copies)
// would not fit in this machine's memory ("train.net.k=100000" once ran for hours silently)
void CheckBatchMemory(const TrainConfig& c) {
  const double frame = double(c.net.image_size) * c.net.image_size * 3 +
                       double(c.net.grid_size) * c.net.grid_size;
  const double bytes = double(c.batch_size) * c.net.k * frame * (1 + 4);
  const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  Require(bytes < memory,
          "a batch of {} windows of k = {} frames at {}x{} needs {:.3g} GB for its inputs alone, "
          "more than this machine's {:.3g} GB: lower train.batch_size or train.net.k",
          c.batch_size, c.net.k, c.net.image_size, c.net.image_size, bytes / 1e9, memory / 1e9);
}

// `config_in` with the network shape of the data; throws when the windows do not fit together
TrainConfig ConfigForData(const TrainConfig& config_in, const data::WindowSource& train,
                          const data::WindowSource& val, const TrainRun& run) {
  // the window shape comes from the data
  const data::WindowShape shape = train.shape();
  Require(val.shape() == shape,
          "validation windows (k={}, l={}, image {}, grid {}) differ from training windows "
          "(k={}, l={}, image {}, grid {})",
          val.shape().k, val.shape().l, val.shape().image_size, val.shape().grid_size, shape.k,
          shape.l, shape.image_size, shape.grid_size);
  Require(train.size() > 0, "no training windows");
  Require(val.size() > 0, "no validation windows");
  Require(!run.out_dir.empty(), "training needs an output folder");
  TrainConfig config = config_in;
  config.net.k = shape.k;
  config.net.l = shape.l;
  config.net.image_size = shape.image_size;
  config.net.grid_size = shape.grid_size;
  Require(shape.inputs == config.net.inputs,
          "the windows carry the input channels [{}] but train.net.inputs is [{}]",
          fmt::join(shape.inputs, ", "), fmt::join(config.net.inputs, ", "));
  config.net.input_dim = shape.input_dim();
  config.net.gesture_classes = config.gesture_head_weight > 0 ? int(kGestureCount) : 0;
  config.Validate();
  CheckBatchMemory(config);
  return config;
}

// the training loss of one epoch so far
struct EpochLoss {
  double sum = 0;
  int64_t batches = 0;
};

// one training run: its data, network, optimizer and progress, shared by the steps of Train
class TrainSession {
 public:
  TrainSession(const TrainConfig& config, const data::WindowSource& train,
               const data::WindowSource& val, const TrainRun& run)
      : config_(config), train_(train), val_(val), run_(run) {}

  const TrainConfig& config() const { return config_; }
  int start_epoch() const { return start_epoch_; }
  bool interrupted() const { return result_.interrupted; }
  TrainResult TakeResult() { return std::move(result_); }

  // rendezvous with the other ranks of a data-parallel job (so a missing rank fails before any
  // work), then the run folder with its config.yaml
  void StartJob();
  // the network and its optimizer: fresh (seeded, statistics from the training windows) or
  // from last.pt; every rank of a job starts from rank 0's weights and normalization buffers
  void MakeNetwork();
  // the validation windows, the batch sizes of this rank and the sampling pool
  void PlanBatches();
  // the progress display (rank 0) and the losses a resumed, complete run reports
  void StartProgress();
  // the batches of one epoch at learning rate `lr`; sets interrupted() when stopped
  EpochLoss TrainEpoch(int epoch, double lr, std::chrono::steady_clock::time_point t0);
  // after an interrupted epoch: last.pt holds the epochs before it
  void SaveInterrupted(int epoch);
  // validation, checkpoints, metrics, curve and the stop request after a completed epoch
  void EndEpoch(int epoch, double lr, std::chrono::steady_clock::time_point t0,
                const EpochLoss& loss);
  // the data-parallel timing and the progress display's last line
  void Finish();

 private:
  // rank 0: the lock on the run folder, stale temporary files removed, and the refusals: a
  // finished run without --resume or --overwrite, --resume of a run of another config
  void GuardRunFolder();
  // the checkpoint to resume from: last.pt, or on the other ranks of a job rank 0's last.pt
  // sent over the process group into a temporary file
  std::string ResumePath();
  // one Adam step on the L2 of the deltas (a job: with the mean gradient of the global batch);
  // sets last_train_, returns whether a rank asked to stop
  bool Step(const Batch& batch);
  // one progress line after `batches_done` batches of `epoch`
  void ShowProgress(int epoch, int64_t batches_done, std::chrono::steady_clock::time_point t0);
  // a checkpoint with the history so far (rank 0 only)
  void Save(const std::string& path, int epoch, bool with_optimizer);
  // Ctrl-C or run.stop
  bool StopRequested() const { return g_sigint.load() || (run_.stop && run_.stop->load()); }

  TrainConfig config_;
  const data::WindowSource& train_;
  const data::WindowSource& val_;
  const TrainRun& run_;
  std::optional<OutputLock> lock_;  // rank 0: the run folder's
  std::optional<internal::DataParallel> dp_;
  bool root_ = true;
  std::string metrics_path_, curve_path_, run_config_;
  TrainResult result_;
  Gesture2PathNet net_{nullptr};
  std::optional<torch::optim::Adam> optimizer_;
  std::vector<torch::Tensor> parameters_;
  int start_epoch_ = 0;
  std::vector<int64_t> val_indices_;
  int64_t batches_ = 0, bs_ = 0;
  int64_t rank_bs_ = 0, rank_offset_ = 0;  // this rank's slice of every global batch
  std::vector<int64_t> pool_;
  std::optional<Progress> progress_;
  int64_t done_ = 0;
  double last_train_ = std::nan(""), last_val_ = std::nan(""), last_gesture_ = std::nan("");
};

// the keys of TrainConfig that --resume may change: how a run is computed, not what it learns,
// and `epochs` (a finished run resumed with more epochs trains on)
constexpr const char* kRuntimeKeys[] = {"threads", "prefetch", "progress_period_s",
                                        "frame_cache_mb", "epochs"};

// what a run folder holds that --overwrite removes (epoch_<e>.pt too)
constexpr const char* kRunFiles[] = {"best.pt", "last.pt", "metrics.csv", "curve.png",
                                     "config.yaml", "data.json"};

void TrainSession::GuardRunFolder() {
  Require(!(run_.resume && run_.overwrite), "train: --resume and --overwrite exclude each other");
  const std::filesystem::path dir(run_.out_dir);
  lock_.emplace(run_.out_dir, OutputKind::kFolder);
  if (RemoveStaleTemps(run_.out_dir) > 0)
    log::info("train: removed the temporary files of an interrupted run in {}", run_.out_dir);
  const bool holds_run = std::filesystem::exists(dir / "last.pt") ||
                         std::filesystem::exists(dir / "best.pt") ||
                         std::filesystem::exists(dir / "metrics.csv");
  if (!run_.resume) {
    RefuseOverwrite(run_.out_dir, holds_run, run_.overwrite,
                    "a training run (best.pt, last.pt, metrics.csv)", ", --resume to continue it");
    // the old run goes as a whole: no checkpoint of it stays beside the new run's
    std::vector<std::filesystem::path> old;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (std::find(std::begin(kRunFiles), std::end(kRunFiles), name) != std::end(kRunFiles) ||
          (name.starts_with("epoch_") && name.ends_with(".pt")))
        old.push_back(entry.path());
    }
    for (const auto& path : old) std::filesystem::remove(path);
    return;
  }
  const std::string data = (dir / "data.json").string();
  if (!run_.data_json.empty() && std::filesystem::exists(data)) {
    const auto was = nlohmann::ordered_json::parse(ReadFile(data), nullptr, false);
    Require(!was.is_discarded(), "train --resume: {} is not valid JSON; pass --overwrite to start "
            "the run over", data);
    const std::string diff = DescribeConfigDiff(was, nlohmann::ordered_json::parse(run_.data_json));
    Require(diff.empty(),
            "train --resume: the run in {} was trained on other data ({}); train on the same "
            "--data and --gestures, pass --overwrite to start it over, or choose another --out",
            run_.out_dir, diff);
  }
  const std::string yaml = (dir / "config.yaml").string();
  if (!std::filesystem::exists(yaml)) return;  // LoadCheckpoint checks the network
  auto was = ToJson(ParseConfigString<TrainConfig>(ReadFile(yaml), yaml));
  auto now = ToJson(config_);
  for (const char* key : kRuntimeKeys) was.erase(key), now.erase(key);
  const std::string diff = DescribeConfigDiff(was, now);
  Require(diff.empty(),
          "train --resume: the run in {} (config.yaml, last.pt) was trained with another config "
          "({}); use the same config, pass --overwrite to start it over, or choose another --out",
          run_.out_dir, diff);
}

void TrainSession::StartJob() {
  // rank 0 owns the run folder: it checks and locks it before any rank meets the others
  if (run_.distributed.rank == 0) {
    MakeDirs(run_.out_dir);
    GuardRunFolder();
  }
  if (run_.distributed.enabled()) {
    Require(config_.batch_size % run_.distributed.world_size == 0,
            "data-parallel training: batch_size {} is not divisible by WORLD_SIZE {} (every rank "
            "trains on batch_size / WORLD_SIZE windows of each batch)",
            config_.batch_size, run_.distributed.world_size);
    dp_.emplace(run_.distributed);
  }
  root_ = !dp_ || dp_->rank() == 0;
  if (root_) MakeDirs(run_.out_dir);
  const std::filesystem::path dir(run_.out_dir);
  result_.best_path = (dir / "best.pt").string();
  result_.last_path = (dir / "last.pt").string();
  metrics_path_ = (dir / "metrics.csv").string();
  curve_path_ = (dir / "curve.png").string();
  if (root_) WriteConfig(config_, (dir / "config.yaml").string());
  if (root_ && !run_.data_json.empty())
    WriteFileAtomic((dir / "data.json").string(), run_.data_json + "\n");
  run_config_ = run_.run_config_json.empty() ? ToJson(config_).dump() : run_.run_config_json;
}

std::string TrainSession::ResumePath() {
  std::string resume_path = result_.last_path;
  if (run_.resume && dp_) {
    const std::string bytes = dp_->BroadcastBytes(root_ ? ReadFile(result_.last_path) : "");
    if (!root_) {
      resume_path = (std::filesystem::temp_directory_path() /
                     fmt::format("g2p_rank{}_{}_last.pt", dp_->rank(), ::getpid()))
                        .string();
      WriteFileAtomic(resume_path, bytes);
    }
  }
  return resume_path;
}

void TrainSession::MakeNetwork() {
  result_.best_val_l2 = std::numeric_limits<double>::infinity();
  const std::string resume_path = ResumePath();
  if (run_.resume) {
    LoadedCheckpoint loaded = LoadCheckpoint(resume_path, &config_.net);
    net_ = loaded.net;
    start_epoch_ = loaded.info.epoch;
    result_.history =
        HistoryFromJson(loaded.train_state_json, result_.last_path, &result_.best_epoch);
    if (result_.best_epoch > 0) result_.best_val_l2 = loaded.info.best_val_l2;
    log::info("resuming {} after epoch {} (best val L2 {:.6g} at epoch {})", result_.last_path,
              start_epoch_, result_.best_val_l2, result_.best_epoch);
  } else {
    torch::manual_seed(config_.seed);
    net_ = Gesture2PathNet(config_.net);
    net_->SetStats(ComputeNormStats(train_, config_.norm_max_windows));
  }
  net_->train();
  optimizer_.emplace(net_->parameters(),
                     torch::optim::AdamOptions(config_.lr).weight_decay(config_.weight_decay));
  if (run_.resume) LoadOptimizerState(resume_path, &*optimizer_);
  if (resume_path != result_.last_path) std::filesystem::remove(resume_path);
  parameters_ = net_->parameters();
  if (dp_) {
    std::vector<torch::Tensor> state = parameters_;
    for (const auto& b : net_->buffers()) state.push_back(b);
    dp_->Broadcast(state);
  }
}

void TrainSession::PlanBatches() {
  // a fixed validation subset (evenly spaced) or every validation window
  const int64_t val_n = config_.val_max_windows > 0
                            ? std::min<int64_t>(val_.size(), config_.val_max_windows)
                            : val_.size();
  for (int64_t i = 0; i < val_n; ++i)
    if (!dp_ || i % dp_->world_size() == dp_->rank())
      val_indices_.push_back(i * val_.size() / val_n);

  batches_ = config_.batches_per_epoch > 0
                 ? config_.batches_per_epoch
                 : (train_.size() + config_.batch_size - 1) / config_.batch_size;
  bs_ = config_.batch_size;
  rank_bs_ = dp_ ? bs_ / dp_->world_size() : bs_;
  rank_offset_ = dp_ ? dp_->rank() * rank_bs_ : 0;
  pool_ = SamplingPool(train_, config_);
}

void TrainSession::StartProgress() {
  if (run_.show_progress && root_)
    progress_.emplace("train", int64_t(config_.epochs - start_epoch_) * batches_, "batches",
                      config_.progress_period_s);
  if (!result_.history.empty()) {  // a resumed run that is already complete reports its last epoch
    last_train_ = result_.history.back().train_l2;
    last_val_ = result_.history.back().val_l2;
  }
}

void TrainSession::Save(const std::string& path, int epoch, bool with_optimizer) {
  if (!root_) return;
  CheckpointMeta meta;
  meta.epoch = epoch;
  meta.best_val_l2 = result_.best_val_l2;
  meta.run_config_json = run_config_;
  meta.train_state_json = HistoryToJson(result_.history, result_.best_epoch).dump();
  SaveCheckpoint(path, *net_, meta, with_optimizer ? &*optimizer_ : nullptr);
}

EpochLoss TrainSession::TrainEpoch(int epoch, double lr,
                                   std::chrono::steady_clock::time_point t0) {
  for (auto& group : optimizer_->param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
  const std::vector<int64_t> order =
      EpochWindowOrder(config_, train_, pool_, epoch, batches_ * bs_);
  auto indices_of = [&](int64_t b) {
    const long first = long(b * bs_ + rank_offset_);
    return std::vector<int64_t>(order.begin() + first, order.begin() + first + long(rank_bs_));
  };
  // the next batch is assembled in a second thread while this one trains
  const data::WindowSource& train = train_;
  const TrainConfig& config = config_;
  auto assemble = [&train, &config, epoch](std::vector<int64_t> idx, int64_t b) {
    Batch batch = AssembleBatch(train, idx);
    if (config.color_jitter > 0) JitterBatchColors(config, epoch, b, &batch);
    return batch;
  };
  const auto launch = config_.prefetch ? std::launch::async : std::launch::deferred;
  std::future<Batch> next = std::async(launch, assemble, indices_of(0), int64_t(0));
  EpochLoss loss;
  for (int64_t b = 0; b < batches_; ++b) {
    if (!dp_ && StopRequested()) {
      result_.interrupted = true;
      break;
    }
    Batch batch = next.get();
    if (b + 1 < batches_) next = std::async(launch, assemble, indices_of(b + 1), b + 1);
    const bool stop_now = Step(batch);
    loss.sum += last_train_;
    ++loss.batches;
    ++done_;
    if (progress_) ShowProgress(epoch, loss.batches, t0);
    if (stop_now) {  // after a completed step, on every rank at once
      result_.interrupted = true;
      break;
    }
  }
  if (next.valid()) next.wait();
  return loss;
}

bool TrainSession::Step(const Batch& batch) {
  optimizer_->zero_grad();
  torch::Tensor loss;
  if (config_.gesture_head_weight > 0) {
    torch::Tensor logits;
    const auto deltas = net_->ForwardWithGesture(batch, &logits, config_.head_data_trains_trunk);
    const torch::Tensor labels = ShownLabels(batch, config_.gesture_label_s,
                                             config_.follow_label_s,
                                             config_.gesture_label_ignore_after);
    loss = DeltaL2(deltas, batch.deltas, batch.delta_weight);
    // a batch without one target would make the mean cross-entropy 0/0
    if ((labels >= 0).any().item<bool>())
      loss = loss + config_.gesture_head_weight *
                        torch::nn::functional::cross_entropy(
                            logits, labels,
                            torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-1));
  } else {
    Require(!batch.delta_weight.defined(),
            "train: head-only windows (--head-data) need the gesture head: set "
            "train.gesture_head_weight > 0");
    loss = DeltaL2(net_->forward(batch.rgb, batch.grid, batch.tau, batch.inputs), batch.deltas);
  }
  loss.backward();
  bool stop_now = false;
  if (dp_) {
    // the reducer: every rank steps with the mean gradient of the global batch; the losses
    // and the stop requests are summed in the same round
    dp_->AverageGradients(parameters_);
    const std::vector<double> sums =
        dp_->Sum({loss.item<double>(), StopRequested() ? 1.0 : 0.0});
    last_train_ = sums[0] / dp_->world_size();
    stop_now = sums[1] > 0;
  } else {
    last_train_ = loss.item<double>();
  }
  optimizer_->step();
  return stop_now;
}

void TrainSession::ShowProgress(int epoch, int64_t batches_done,
                                std::chrono::steady_clock::time_point t0) {
  const double rate = double(batches_done) / std::max(1e-9, Seconds(t0));
  std::string val_text = std::isnan(last_val_) ? "-" : fmt::format("{:.4g}", last_val_);
  if (!std::isnan(last_gesture_))
    val_text += fmt::format(" (gesture phase {:.4g})", last_gesture_);
  progress_->Update(done_, fmt::format("epoch {}/{} | {:.2f} batch/s | train {:.4g} | val {}",
                                       epoch, config_.epochs, rate, last_train_, val_text));
}

void TrainSession::SaveInterrupted(int epoch) {
  // keep what was learned; the interrupted epoch is run again on resume
  Save(result_.last_path, epoch - 1, true);
  log::warn("interrupted in epoch {}: saved {} (resume with --resume)", epoch, result_.last_path);
}

void TrainSession::EndEpoch(int epoch, double lr, std::chrono::steady_clock::time_point t0,
                            const EpochLoss& loss) {
  EpochMetrics m;
  m.epoch = epoch;
  m.train_l2 = loss.sum / double(std::max<int64_t>(1, loss.batches));
  std::vector<double> sums = ValidationSums(*net_, val_, val_indices_, int(bs_), config_);
  if (dp_) sums = dp_->Sum(sums);
  const ValidationL2 v = ValidationMeans(sums);
  m.val_l2 = v.all;
  m.val_l2_gesture = v.gesture;
  m.lr = lr;
  m.seconds = Seconds(t0);
  // a diverged run (or non-finite data that got past the reader) is an error, not a run without
  // best.pt that exits 0
  Require(std::isfinite(m.train_l2) && std::isfinite(m.val_l2),
          "training diverged in epoch {}: train L2 {}, validation L2 {} (non-finite); lower "
          "train.lr, or check the data", epoch, m.train_l2, m.val_l2);
  last_val_ = m.val_l2;
  last_gesture_ = m.val_l2_gesture;
  result_.history.push_back(m);
  if (m.val_l2 < result_.best_val_l2) {
    result_.best_val_l2 = m.val_l2;
    result_.best_epoch = epoch;
    Save(result_.best_path, epoch, false);
  }
  Save(result_.last_path, epoch, true);
  if (config_.save_every > 0 && epoch % config_.save_every == 0)
    Save(fmt::format("{}/epoch_{:03d}.pt", run_.out_dir, epoch), epoch, false);
  if (root_) {
    WriteMetricsCsv(result_.history, metrics_path_);
    DrawTrainingCurve(result_.history, curve_path_, run_.out_dir);
  }
  log::debug("epoch {}: train {:.6g} val {:.6g} lr {:.3g} {:.1f}s", epoch, m.train_l2, m.val_l2,
             m.lr, m.seconds);
  if (run_.on_epoch) run_.on_epoch(m);
  const bool stop_after_epoch =
      dp_ ? dp_->Sum({StopRequested() ? 1.0 : 0.0})[0] > 0 : StopRequested();
  if (stop_after_epoch && epoch < config_.epochs) {
    result_.interrupted = true;
    log::warn("interrupted after epoch {}: {} is up to date (resume with --resume)", epoch,
              result_.last_path);
  }
}

void TrainSession::Finish() {
  if (dp_ && dp_->reduce_calls() > 0)
    log::info("data-parallel rank {} of {}: gradient all-reduce {:.2f} ms per step ({} steps)",
              dp_->rank(), dp_->world_size(), dp_->reduce_ms() / double(dp_->reduce_calls()),
              dp_->reduce_calls());
  if (progress_)
    progress_->Finish(fmt::format("train {:.4g} | val {:.4g} | best {:.4g} (epoch {})",
                                  last_train_, last_val_, result_.best_val_l2,
                                  result_.best_epoch));
}

}  // namespace

TrainResult Train(const TrainConfig& config_in, const data::WindowSource& train_in,
                  const data::WindowSource& val, const TrainRun& run) {
  // augmentation: the mirror images of the left/right windows join the training windows
  std::optional<MirroredWindows> mirrored;
  if (config_in.mirror) mirrored.emplace(train_in);
  const data::WindowSource& train = mirrored ? *mirrored : train_in;
  if (mirrored)
    log::info("mirror augmentation: {} mirrored left/right windows added to {}",
              train.size() - train_in.size(), train_in.size());
  // tiny Adam moments and activations would otherwise become denormals, which are very slow
  at::globalContext().setFlushDenormal(true);
  TrainSession session(ConfigForData(config_in, train, val, run), train, val, run);
  TuneMalloc();
  torch::set_num_threads(session.config().threads);
  session.StartJob();
  session.MakeNetwork();
  session.PlanBatches();
  SigintScope sigint(run.handle_sigint);
  session.StartProgress();
  for (int epoch = session.start_epoch() + 1;
       epoch <= session.config().epochs && !session.interrupted(); ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    const double lr = LearningRate(session.config(), epoch);
    const EpochLoss loss = session.TrainEpoch(epoch, lr, t0);
    if (session.interrupted()) {
      session.SaveInterrupted(epoch);
      break;
    }
    session.EndEpoch(epoch, lr, t0, loss);
  }
  session.Finish();
  return session.TakeResult();
}

TrainResult TrainFromSources(const TrainConfig& config, const data::WindowSource& train,
                             const data::WindowSource& val, const TrainRun& run) {
  const auto s = train.shape();
  log::info("training on {} windows, validating on {} (k={}, l={}, image {}, grid {}) -> {}",
            train.size(), val.size(), s.k, s.l, s.image_size, s.grid_size, run.out_dir);
  TrainResult result = Train(config, train, val, run);
  if (run.distributed.rank > 0)
    log::info("rank {} of {} done (rank 0 wrote {})", run.distributed.rank,
              run.distributed.world_size, run.out_dir);
  else if (result.best_epoch > 0)
    log::info("best validation L2 {:.6g} m^2 at epoch {}: {}", result.best_val_l2,
              result.best_epoch, result.best_path);
  return result;
}

}  // namespace g2p::model
