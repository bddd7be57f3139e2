#include "data_parallel.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>
#include <cstring>

#include "g2p/core/error.h"
#include "g2p/core/log.h"

namespace g2p::model {

namespace {

std::string FirstLine(const std::string& s) {
  const auto end = s.find('\n');
  return end == std::string::npos ? s : s.substr(0, end);
}

int EnvInt(const char* name, const char* value, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  Require(end != value && *end == '\0' && v >= lo && v <= hi,
          "environment variable {}='{}': expected an integer in [{}, {}]", name, value, lo, hi);
  return int(v);
}

}  // namespace

void DistributedConfig::Validate() const {
  Require(world_size >= 1 && world_size <= 4096, "WORLD_SIZE must be in [1, 4096], got {}",
          world_size);
  Require(rank >= 0 && rank < world_size, "RANK must be in [0, WORLD_SIZE = {}), got {}",
          world_size, rank);
  Require(master_port >= 1 && master_port <= 65535, "MASTER_PORT must be in [1, 65535], got {}",
          master_port);
  Require(!master_addr.empty(), "MASTER_ADDR is empty");
  Require(timeout_s > 0 && timeout_s <= 86400, "the data-parallel timeout must be in (0, 86400] s");
}

std::optional<DistributedConfig> DistributedFromEnv(double timeout_s) {
  const char* world = std::getenv("WORLD_SIZE");
  if (world == nullptr) return std::nullopt;
  DistributedConfig c;
  c.world_size = EnvInt("WORLD_SIZE", world, 1, 4096);
  c.timeout_s = timeout_s;
  auto need = [&](const char* name) {
    const char* v = std::getenv(name);
    Require(v != nullptr || c.world_size == 1,
            "WORLD_SIZE={} is set but {} is not (data-parallel training needs RANK, WORLD_SIZE, "
            "MASTER_ADDR and MASTER_PORT)",
            c.world_size, name);
    return v;
  };
  if (const char* v = need("RANK")) c.rank = EnvInt("RANK", v, 0, c.world_size - 1);
  if (const char* v = need("MASTER_ADDR")) c.master_addr = v;
  if (const char* v = need("MASTER_PORT")) c.master_port = EnvInt("MASTER_PORT", v, 1, 65535);
  if (const char* v = std::getenv("LOCAL_RANK")) c.local_rank = EnvInt("LOCAL_RANK", v, 0, 4095);
  if (const char* v = std::getenv("GLOO_SOCKET_IFNAME")) c.socket_ifname = v;
  c.Validate();
  return c;
}

namespace internal {

struct DataParallel::Impl {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::chrono::milliseconds timeout{0};
};

namespace {

// runs one collective; a peer that died or stalls becomes one g2p::Error
template <class F>
void Collective(const DistributedConfig& c, const char* what, F&& start) {
  try {
    start()->wait();
  } catch (const std::exception& e) {
    Fail("data-parallel training, rank {} of {}: {} failed (a rank died, stalled longer than "
         "{:g} s, or lost its connection): {}",
         c.rank, c.world_size, what, c.timeout_s, FirstLine(e.what()));
  }
}

}  // namespace

DataParallel::DataParallel(const DistributedConfig& config)
    : impl_(std::make_unique<Impl>()), config_(config) {
  config_.Validate();
  const auto timeout = std::chrono::milliseconds(int64_t(config_.timeout_s * 1000));
  impl_->timeout = timeout;
  const std::string where = fmt::format("{}:{}", config_.master_addr, config_.master_port);
  log::info("data-parallel rank {} of {}: rendezvous at {} (timeout {:g} s)", config_.rank,
            config_.world_size, where, config_.timeout_s);
  c10d::TCPStoreOptions opts;
  opts.port = uint16_t(config_.master_port);
  opts.isServer = config_.rank == 0;
  opts.numWorkers = size_t(config_.world_size);
  opts.waitWorkers = true;
  opts.timeout = timeout;
  try {
    impl_->store = c10::make_intrusive<c10d::TCPStore>(config_.master_addr, opts);
  } catch (const std::exception& e) {
    const std::string msg = FirstLine(e.what());
    if (config_.rank == 0 && msg.find("in use") != std::string::npos)
      Fail("data-parallel rank 0: MASTER_PORT {} is already in use on {} (pick another port): {}",
           config_.master_port, config_.master_addr, msg);
    if (config_.rank == 0)
      Fail("data-parallel rank 0: not all {} ranks joined the rendezvous at {} within {:g} s "
           "(is every rank started, with the same MASTER_ADDR and MASTER_PORT?): {}",
           config_.world_size, where, config_.timeout_s, msg);
    Fail("data-parallel rank {}: cannot join the rendezvous at {} within {:g} s (is rank 0 "
         "running, and MASTER_ADDR reachable from here?): {}",
         config_.rank, where, config_.timeout_s, msg);
  }
  try {
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    if (!config_.socket_ifname.empty())
      options->devices.push_back(
          c10d::ProcessGroupGloo::createDeviceForInterface(config_.socket_ifname));
    else if (config_.master_addr == "127.0.0.1" || config_.master_addr == "localhost")
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    options->threads = 1;
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, config_.rank,
                                                                config_.world_size, options);
  } catch (const std::exception& e) {
    Fail("data-parallel rank {} of {}: the ranks did not all connect through {} within {:g} s (is "
         "every rank started, with the same WORLD_SIZE?): {}",
         config_.rank, config_.world_size, where, config_.timeout_s, FirstLine(e.what()));
  }
  log::info("data-parallel rank {} of {}: connected", config_.rank, config_.world_size);
}

DataParallel::~DataParallel() = default;

void DataParallel::Broadcast(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& t : tensors) {
    std::vector<torch::Tensor> one{t.is_contiguous() ? t : t.contiguous()};
    Collective(config_, "broadcast", [&] { return impl_->group->broadcast(one); });
    if (!t.is_contiguous()) t.copy_(one[0]);
  }
}

void DataParallel::AverageGradients(const std::vector<torch::Tensor>& parameters,
                                    int64_t bucket_bytes) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  const double scale = 1.0 / double(config_.world_size);
  size_t first = 0;
  while (first < parameters.size()) {
    // one bucket: consecutive parameters up to bucket_bytes (at least one)
    size_t last = first;
    int64_t bytes = 0;
    while (last < parameters.size() &&
           (last == first || bytes + parameters[last].numel() * 4 <= bucket_bytes))
      bytes += parameters[last++].numel() * 4;
    std::vector<torch::Tensor> flat_parts;
    for (size_t i = first; i < last; ++i) {
      const torch::Tensor& p = parameters[i];
      flat_parts.push_back(p.grad().defined() ? p.grad().reshape(-1)
                                              : torch::zeros({p.numel()}, p.options()));
    }
    std::vector<torch::Tensor> bucket{torch::cat(flat_parts)};
    Collective(config_, "gradient all-reduce", [&] { return impl_->group->allreduce(bucket); });
    bucket[0].mul_(scale);
    int64_t offset = 0;
    for (size_t i = first; i < last; ++i) {
      torch::Tensor p = parameters[i];
      const int64_t n = p.numel();
      torch::Tensor part = bucket[0].narrow(0, offset, n).view_as(p);
      if (p.grad().defined())
        p.mutable_grad().copy_(part);
      else
        p.mutable_grad() = part.clone();
      offset += n;
    }
    first = last;
  }
  reduce_ms_ +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++reduce_calls_;
}

std::vector<double> DataParallel::Sum(const std::vector<double>& values) {
  if (values.empty()) return {};
  std::vector<torch::Tensor> t{torch::tensor(values, torch::kDouble)};
  Collective(config_, "all-reduce", [&] { return impl_->group->allreduce(t); });
  std::vector<double> out(values.size());
  std::memcpy(out.data(), t[0].data_ptr<double>(), out.size() * sizeof(double));
  return out;
}

std::string DataParallel::BroadcastBytes(const std::string& bytes) {
  std::vector<double> size{config_.rank == 0 ? double(bytes.size()) : 0.0};
  std::vector<torch::Tensor> n{torch::tensor(size, torch::kDouble)};
  Collective(config_, "broadcast", [&] { return impl_->group->broadcast(n); });
  const auto count = int64_t(n[0].item<double>());
  std::vector<torch::Tensor> data{torch::empty({count}, torch::kUInt8)};
  if (config_.rank == 0 && count > 0) std::memcpy(data[0].data_ptr<uint8_t>(), bytes.data(), bytes.size());
  if (count > 0) Collective(config_, "broadcast", [&] { return impl_->group->broadcast(data); });
  return std::string(reinterpret_cast<const char*>(data[0].data_ptr<uint8_t>()), size_t(count));
}

}  // namespace internal
}  // namespace g2p::model
