#pragma once
/// The (k, l) subsequence sampler: which windows a trajectory has, and their targets.
///
/// A trajectory of T samples (poses p_0..p_{T-1}, observations s_0..s_{T-1}) gives one window per
/// step n. The window at n holds the k observations s_{n-k+1..n} and the l deltas
/// delta_{n+1..n+l}, delta_i = p_i - p_{i-1}, rotated into the robot frame at step n
/// (R(theta_n)^T (p_i - p_{i-1})); tau = R(theta_n)^T (g_n - p_n).
///
/// Padding (documented choice):
/// - start: history indices before 0 repeat the first observation s_0 (the robot stood still
///   before the episode), so windows start at n = 0;
/// - end (pad_end = true, the default): deltas after the last pose are zero (the robot stays
///   where the demonstration ended, at its goal), so windows run to n = T-1; every step gives a
///   window, T windows per trajectory. With pad_end = false only windows whose l deltas are all
///   real are kept: n = 0..T-1-l (T-l windows, none when T <= l).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace g2p::data {

/// The number of windows of a trajectory of `length` samples.
int64_t WindowCount(int64_t length, int l, bool pad_end);

/// The k observation indices of the window at step n, oldest first, clamped at 0.
void HistoryIndices(int64_t n, int k, std::vector<int64_t>* out);

/// tau and the l deltas of the window at step n from world poses (T x 3: x, y, theta) and world
/// goals (T x 2), both row-major. Throws g2p::Error when n is outside [0, T).
void WindowTargets(std::span<const double> pose, std::span<const double> goal, int64_t n, int l,
                   std::array<float, 2>* tau, std::vector<float>* deltas);

}  // namespace g2p::data
