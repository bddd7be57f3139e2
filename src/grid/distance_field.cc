#include "g2p/grid/distance_field.h"

#include <algorithm>
#include <cmath>

#include "g2p/core/error.h"

namespace g2p::grid {
namespace {

// "no feature": finite so that parabola intersections never compute inf - inf
constexpr double kFar = 1e20;

// Felzenszwalb-Huttenlocher 1D squared distance transform, in place:
// f[q] <- min_p (q - p)^2 + f[p], where samples with f[p] >= kFar are not sites (a line without
// any site stays kFar). The lower envelope of the parabolas is kept on a stack: site v[k] with
// g[k] = f[v] + v^2, starting at the intersection zn[k] / zd[k] (zd > 0) with the site below it.
// Intersections stay fractions so that the loop has no division; every quantity is an integer
// well below 2^53, so the comparisons are exact.
void SquaredEdt1d(double* f, int n, bool left_bound, bool right_bound, int* v, double* g,
                  double* zn, double* zd) {
  // short lines with a site at each end: brute force has no data-dependent branch, which beats
  // the envelope's unpredictable pops on cluttered maps
  constexpr int kShort = 16;
  if (n <= kShort && left_bound && right_bound) {
    double out[kShort];
    for (int q = 0; q < n; ++q) {
      double best = f[0] + double(q) * q;
      for (int p = 1; p < n; ++p) best = std::min(best, double(q - p) * (q - p) + f[p]);
      out[q] = best;
    }
    std::copy(out, out + n, f);
    return;
  }
  // a site p between bounds l and r (sites with f = 0 at the ends of the line) can only be
  // strictly lowest somewhere if f[p] < max_q min((q - l)^2, (r - q)^2) - (q - p)^2, which is
  // (p - l)(r - p) (at the midpoint q); with one bound the other end of the line is the
  // farthest q. Other sites never change the minimum, so they are skipped.
  const double l = 0.0, r = n - 1.0;
  int top = -1;
  // lower envelope: add parabolas left to right, popping those the new one hides
  for (int q = 0; q < n; ++q) {
    const double fq = f[q];
    if (fq >= kFar) continue;
    if (fq > 0.0) {
      if (left_bound && right_bound) {
        if (fq >= (q - l) * (r - q)) continue;
      } else if (left_bound) {
        if (fq >= (q - l) * (2.0 * r - q - l)) continue;
      } else if (right_bound) {
        if (fq >= (r - q) * (r + q - 2.0 * l)) continue;
      }
    }
    const double gq = fq + double(q) * q;
    if (top < 0) {
      top = 0;
      v[0] = q;
      g[0] = gq;
      continue;
    }
    double num = gq - g[top], den = 2.0 * (q - v[top]);
    // the new parabola is below v[top] from num/den on; pop v[top] if that is before it starts
    while (top > 0 && num * zd[top] <= zn[top] * den) {
      --top;
      num = gq - g[top];
      den = 2.0 * (q - v[top]);
    }
    ++top;
    v[top] = q;
    g[top] = gq;
    zn[top] = num;
    zd[top] = den;
  }
  if (top < 0) return;  // no site: the line stays far
  // read the envelope out left to right: (q - p)^2 + f[p] = g - 2 q p + q^2
  int k = 0;
  for (int q = 0; q < n; ++q) {
    while (k < top && zn[k + 1] < q * zd[k + 1]) ++k;
    f[q] = g[k] + double(q) * (q - 2.0 * v[k]);
  }
}

// pass 1 (columns), the sweep down: per column the distance in cells to the nearest feature
// above (outside: feature = occupied, inside: feature = free), far_cells when none; rows are
// processed whole so that memory is read contiguously. Returns whether any cell is occupied.
bool SweepColumnsDown(const OccupancyGrid& grid, const DistanceFieldOptions& options,
                      double far_cells, double* outside, double* inside) {
  const int w = grid.width(), h = grid.height();
  const int8_t threshold = options.occupied_threshold;
  const bool unknown_occupied = options.unknown_is_occupied;
  const std::span<const int8_t> cells = grid.data();
  auto occupied = [&](size_t i) {
    const int8_t c = cells[i];
    return c >= threshold || (unknown_occupied && c == OccupancyGrid::kUnknown);
  };
  bool any_occupied = false;
  for (int x = 0; x < w; ++x) {
    const bool occ = occupied(size_t(x));
    any_occupied |= occ;
    outside[x] = occ ? 0.0 : far_cells;
    inside[x] = occ ? far_cells : 0.0;
  }
  for (int y = 1; y < h; ++y) {
    const size_t row = size_t(y) * w, prev = row - w;
    for (int x = 0; x < w; ++x) {
      const bool occ = occupied(row + x);
      any_occupied |= occ;
      outside[row + x] = occ ? 0.0 : outside[prev + x] + 1.0;
      inside[row + x] = occ ? inside[prev + x] + 1.0 : 0.0;
    }
  }
  return any_occupied;
}

// pass 1 (columns), the sweep up, then the squares, mapping "no feature in this column" to far
void SweepColumnsUpAndSquare(int w, int h, double far_cells, double* outside, double* inside) {
  for (int y = h - 2; y >= 0; --y) {
    const size_t row = size_t(y) * w, next = row + w;
    for (int x = 0; x < w; ++x) {
      outside[row + x] = std::min(outside[row + x], outside[next + x] + 1.0);
      inside[row + x] = std::min(inside[row + x], inside[next + x] + 1.0);
    }
  }
  const size_t n = size_t(w) * h;
  for (size_t i = 0; i < n; ++i) {
    const double o = outside[i], in = inside[i];
    outside[i] = o >= far_cells ? kFar : o * o;
    inside[i] = in >= far_cells ? kFar : in * in;
  }
}

// pass 2 on one row of w cells: each run of free cells is transformed on the outside values
// `out` together with its two bounding cells, each run of occupied cells on the inside values
// `in` (v, f, d, z: SquaredEdt1d's work buffers)
void TransformRowRuns(double* out, double* in, int w, int* v, double* f, double* d, double* z) {
  for (int a = 0; a < w;) {
    // the run [a, b) of cells of one class: free cells have inside = 0 from pass 1
    const bool run_free = in[a] == 0.0;
    int b = a + 1;
    while (b < w && (in[b] == 0.0) == run_free) ++b;
    const int lo = std::max(a - 1, 0), hi = std::min(b + 1, w);
    SquaredEdt1d((run_free ? out : in) + lo, hi - lo, a > 0, b < w, v, f, d, z);
    a = b;
  }
}

// the signed value in metres of one row: a free cell has inside = 0 and an occupied one
// outside = 0; both clamped to dmax
void SignedRow(const double* out, const double* in, int w, double res, double dmax,
               double* value) {
  for (int x = 0; x < w; ++x) {
    const double o = out[x] >= kFar ? dmax : std::min(std::sqrt(out[x]) * res, dmax);
    const double i = in[x] >= kFar ? dmax : std::min(std::sqrt(in[x]) * res, dmax);
    value[x] = o - i;
  }
}

}  // namespace

DistanceField::DistanceField(const OccupancyGrid& grid, const DistanceFieldOptions& options)
    : options_(options) {
  Update(grid);
}

void DistanceField::Update(const OccupancyGrid& grid) {
  Require(!grid.empty(), "DistanceField: the occupancy grid is empty");
  Require(options_.max_distance > 0.0, "DistanceField: max_distance must be > 0, got {}",
          options_.max_distance);
  const int w = grid.width(), h = grid.height();
  const size_t n = size_t(w) * h;
  width_ = w;
  height_ = h;
  resolution_ = grid.resolution();
  origin_ = grid.origin();
  // buffers: resize only changes capacity when the grid grew
  if (values_.size() != n) values_.resize(n);
  if (outside_.size() != n) outside_.resize(n);
  if (inside_.size() != n) inside_.resize(n);
  const size_t line = size_t(std::max(w, h));
  if (f_.size() != line) f_.resize(line);
  if (d_.size() != line) d_.resize(line);
  if (v_.size() != line) v_.resize(line);
  if (z_.size() != line + 1) z_.resize(line + 1);

  // pass 1 (columns): the 1D transform of a 0/far function is the squared distance to the
  // nearest feature in the column, found with one sweep down and one sweep up. Distances are in
  // cells, kept unsquared until the end of the pass.
  const double far_cells = double(w + h + 1);  // farther than any in-grid distance
  // no obstacle at all: the field is max_distance everywhere
  if (!SweepColumnsDown(grid, options_, far_cells, outside_.data(), inside_.data())) {
    std::fill(values_.begin(), values_.end(), options_.max_distance);
    return;
  }
  SweepColumnsUpAndSquare(w, h, far_cells, outside_.data(), inside_.data());

  // pass 2 (rows): Felzenszwalb-Huttenlocher along each row. A free cell's nearest occupied
  // site beyond the run of free cells it lies in is never closer than the occupied cell that
  // ends the run (whose column value is 0), so each run of free cells is transformed on its
  // own together with its two bounding cells, and likewise each run of occupied cells on the
  // inside values: every cell is transformed once, not twice.
  const double res = resolution_, dmax = options_.max_distance;
  for (int y = 0; y < h; ++y) {
    const size_t row = size_t(y) * w;
    double* out = &outside_[row];
    double* in = &inside_[row];
    TransformRowRuns(out, in, w, v_.data(), f_.data(), d_.data(), z_.data());
    SignedRow(out, in, w, res, dmax, &values_[row]);
  }
}

double DistanceField::Distance(const Eigen::Vector2d& p) const {
  return Evaluate(p, nullptr, nullptr);
}

double DistanceField::Evaluate(const Eigen::Vector2d& p, Eigen::Vector2d* gradient,
                               Eigen::Matrix2d* hessian) const {
  // a field that was never computed: no obstacle anywhere
  if (values_.empty()) {
    if (gradient != nullptr) gradient->setZero();
    if (hessian != nullptr) hessian->setZero();
    return options_.max_distance;
  }
  // continuous coordinates with cell centres on integers: u = 0 at the centre of column 0
  const Eigen::Vector2d local = origin_.InverseTransformPoint(p);
  double u = local.x() / resolution_ - 0.5;
  double v = local.y() / resolution_ - 0.5;
  // clamp to the outermost centres; a clamped axis has no derivative
  double su = 1.0, sv = 1.0;
  if (!(u > 0.0)) u = 0.0, su = 0.0;
  if (!(u < width_ - 1.0)) u = width_ - 1.0, su = 0.0;
  if (!(v > 0.0)) v = 0.0, sv = 0.0;
  if (!(v < height_ - 1.0)) v = height_ - 1.0, sv = 0.0;
  // the cell of four centres around (u, v); a grid one cell wide uses the same column twice
  const int i0 = std::min(int(u), std::max(width_ - 2, 0));
  const int j0 = std::min(int(v), std::max(height_ - 2, 0));
  const int i1 = std::min(i0 + 1, width_ - 1), j1 = std::min(j0 + 1, height_ - 1);
  const double tx = u - i0, ty = v - j0;
  const double v00 = values_[size_t(j0) * width_ + i0], v10 = values_[size_t(j0) * width_ + i1];
  const double v01 = values_[size_t(j1) * width_ + i0], v11 = values_[size_t(j1) * width_ + i1];
  const double a = v00 + tx * (v10 - v00), b = v01 + tx * (v11 - v01);
  const double value = a + ty * (b - a);
  if (gradient == nullptr && hessian == nullptr) return value;
  // derivatives of the bilinear form in (u, v), then chained to the parent frame:
  // (u, v) = R^T (p - t) / res  =>  d/dp = R d/d(u,v) / res
  const double du = su * ((1.0 - ty) * (v10 - v00) + ty * (v11 - v01));
  const double dv = sv * ((1.0 - tx) * (v01 - v00) + tx * (v11 - v10));
  const double duv = su * sv * (v00 - v10 - v01 + v11);
  const double c = std::cos(origin_.theta), s = std::sin(origin_.theta);
  const double inv = 1.0 / resolution_;
  if (gradient != nullptr) {
    *gradient << inv * (c * du - s * dv), inv * (s * du + c * dv);
  }
  if (hessian != nullptr) {
    // R [[0, duv], [duv, 0]] R^T / res^2
    const double k = duv * inv * inv;
    *hessian << -2.0 * c * s * k, (c * c - s * s) * k, (c * c - s * s) * k, 2.0 * c * s * k;
  }
  return value;
}

}  // namespace g2p::grid
