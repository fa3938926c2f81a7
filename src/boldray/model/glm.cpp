#include "boldray/model/glm.h"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <optional>

#include "boldray/util/error.h"
#include "boldray/util/parallel.h"

namespace boldray::model {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

std::vector<std::size_t> allColumns(std::size_t p) {
  std::vector<std::size_t> all(p);
  for (std::size_t c = 0; c < p; ++c) all[c] = c;
  return all;
}

/// The design's first `rows` rows of `columns` as a matrix.
Matrix designMatrix(const DesignMatrix& d, std::int64_t rows,
                    const std::vector<std::size_t>& columns) {
  Matrix x(rows, static_cast<Eigen::Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c)
    for (std::int64_t t = 0; t < rows; ++t)
      x(t, Eigen::Index(c)) = d.columns[columns[c]][std::size_t(t)];
  return x;
}

/// Throws an Error naming each of `columns` that the columns before it already span.
void checkFullRank(const DesignMatrix& d, const std::vector<std::size_t>& columns,
                   const Matrix& x) {
  std::vector<std::string> collinear;
  Matrix kept(x.rows(), 0);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    Matrix with(x.rows(), kept.cols() + 1);
    with << kept, x.col(c);
    Eigen::ColPivHouseholderQR<Matrix> qr(with);
    qr.setThreshold(1e-10);
    if (qr.rank() == with.cols())
      kept = with;
    else
      collinear.push_back(d.names[columns[std::size_t(c)]]);
  }
  if (collinear.empty()) return;
  std::string list;
  for (const std::string& n : collinear) list += (list.empty() ? "" : ", ") + n;
  throw Error("the design is rank deficient: " + list +
              (collinear.size() > 1 ? " are combinations" : " is a combination") +
              " of the columns before (drop a confound, or model fewer trial types)");
}

double dot(const double* a, const Vector& b) {
  double s = 0;
  for (Eigen::Index i = 0; i < b.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

const std::vector<std::string>& noiseModelNames() {
  static const std::vector<std::string> names = {"ols", "ar1"};
  return names;
}

NoiseModel noiseModelFromName(const std::string& name) {
  if (name == "ols") return NoiseModel::Ols;
  if (name == "ar1") return NoiseModel::Ar1;
  throw Error("--noise-model '" + name + "': unknown (ols, ar1)");
}

/// Throws an Error when `rows` time points are too few for `p` regressors.
void checkLongEnough(std::int64_t rows, std::size_t p) {
  if (rows <= std::int64_t(p))
    throw Error("the run has " + std::to_string(rows) + " time points, the design " +
                std::to_string(p) + " regressors: a fit needs more time points than regressors");
}

GlmAccumulator::GlmAccumulator(const DesignMatrix& design, std::vector<std::int64_t> voxels,
                               std::array<std::int64_t, 3> dims)
    : GlmAccumulator(design, std::move(voxels), dims, false) {}

GlmAccumulator GlmAccumulator::growing(const DesignMatrix& design, std::vector<std::int64_t> voxels,
                                       std::array<std::int64_t, 3> dims) {
  return GlmAccumulator(design, std::move(voxels), dims, true);
}

GlmAccumulator::GlmAccumulator(const DesignMatrix& design, std::vector<std::int64_t> voxels,
                               std::array<std::int64_t, 3> dims, bool growing)
    : design_(&design),
      growing_(growing),
      p_(design.columnCount()),
      n_(design.rows),
      voxels_(std::move(voxels)) {
  if (!growing) {
    checkLongEnough(n_, p_);
    const std::vector<std::size_t> all = allColumns(p_);
    checkFullRank(design, all, designMatrix(design, n_, all));
  }
  const std::size_t v = voxels_.size();
  s0_.assign(v * p_, 0);
  s1_.assign(v * p_, 0);
  s2_.assign(v * p_, 0);
  q0_.assign(v, 0);
  q1_.assign(v, 0);
  previous_.assign(v, 0);
  first_.assign(v, 0);
  if (dims[0] > 0) {  // each voxel's next along x, y and z, when it is in the mask too
    neighbour_.assign(3 * v, -1);
    cross_.assign(3 * v, 0);
    const std::array<std::int64_t, 3> stride = {1, dims[0], dims[0] * dims[1]};
    for (std::size_t k = 0; k < v; ++k) {
      const std::int64_t i = voxels_[k];
      const std::array<std::int64_t, 3> at = {i % dims[0], i / dims[0] % dims[1],
                                              i / (dims[0] * dims[1])};
      for (std::size_t a = 0; a < 3; ++a) {
        if (at[a] + 1 >= dims[a]) continue;
        const auto next = std::lower_bound(voxels_.begin(), voxels_.end(), i + stride[a]);
        if (next != voxels_.end() && *next == i + stride[a])
          neighbour_[3 * k + a] = next - voxels_.begin();
      }
    }
  }
}

void GlmAccumulator::add(std::int64_t t, const float* volume) {
  if (t != next_)
    throw Error("the GLM takes time points in order: " + std::to_string(next_) + " next, not " +
                std::to_string(t));
  if (!growing_ && t >= n_) throw Error("the GLM's run has " + std::to_string(n_) + " time points");
  if (t >= design_->rows)
    throw Error("the growing design has " + std::to_string(design_->rows) + " rows, not " +
                std::to_string(t + 1));
  std::vector<double> x(p_), xBefore(p_);
  for (std::size_t c = 0; c < p_; ++c) {
    x[c] = design_->columns[c][std::size_t(t)];
    xBefore[c] = t > 0 ? design_->columns[c][std::size_t(t - 1)] : 0;
  }
  const std::size_t p = p_;
  parallel::forRanges(std::size_t{0}, voxels_.size(), std::size_t{4096},
                      [&](std::size_t begin, std::size_t end) {
                        for (std::size_t k = begin; k < end; ++k) {
                          const float value = volume[voxels_[k]];
                          if (t == 0) first_[k] = value;
                          const double y = double(value) - double(first_[k]);
                          double* s0 = &s0_[k * p];
                          for (std::size_t c = 0; c < p; ++c) s0[c] += x[c] * y;
                          q0_[k] += y * y;
                          if (t > 0) {
                            const double before = previous_[k];
                            double *s1 = &s1_[k * p], *s2 = &s2_[k * p];
                            for (std::size_t c = 0; c < p; ++c) {
                              s1[c] += x[c] * before;
                              s2[c] += xBefore[c] * y;
                            }
                            q1_[k] += y * before;
                          }
                          previous_[k] = y;
                        }
                      });
  if (!cross_.empty())  // this time point's y of each voxel with its neighbours'
    parallel::forRanges(std::size_t{0}, voxels_.size(), std::size_t{4096},
                        [&](std::size_t begin, std::size_t end) {
                          for (std::size_t k = begin; k < end; ++k)
                            for (std::size_t a = 0; a < 3; ++a) {
                              const std::int64_t n = neighbour_[3 * k + a];
                              if (n >= 0)
                                cross_[3 * k + a] += previous_[k] * previous_[std::size_t(n)];
                            }
                        });
  ++next_;
}

/// The relation between the residuals' lag-1 correlation r and the noise's ρ, for a design X:
/// with R = I − X(XᵀX)⁻¹Xᵀ, S the symmetric lag-1 matrix (rᵀSr = Σ r_t r_{t+1}) and V(ρ) the
/// AR(1) correlation ρ^|i−j|, E[rᵀSr] / E[rᵀr] = tr(RSR V) / tr(R V) =: f(ρ), increasing in ρ.
/// f is tabled on a fine grid of ρ and inverted by interpolation. Worsley et al. (2002) take f to
/// first order in ρ; on `synth --realistic` runs (ρ 0.3, 160 volumes, cosine drift) that left ρ
/// 0.012 low and z's spread on null runs at 1.02. Each trace is a sum over R's and RSR's
/// diagonals (Σ_k ρ^k d_k), so a table entry costs n.
class ArBiasCorrection {
 public:
  ArBiasCorrection(const Matrix& x, const Matrix& gramInverse) {
    const Eigen::Index n = x.rows();
    const Matrix r = Matrix::Identity(n, n) - x * gramInverse * x.transpose();
    Matrix rs = Matrix::Zero(n, n);  // R S
    rs.rightCols(n - 1) += 0.5 * r.leftCols(n - 1);
    rs.leftCols(n - 1) += 0.5 * r.rightCols(n - 1);
    const Matrix rsr = rs * r;
    std::vector<double> dr(std::size_t(n), 0), drsr(std::size_t(n), 0);  // Σ of both k-th diagonals
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) {
        dr[std::size_t(std::abs(i - j))] += r(i, j);
        drsr[std::size_t(std::abs(i - j))] += rsr(i, j);
      }
    for (int g = 0; g < kSteps; ++g) {
      const double rho = rhoAt(g);
      double num = 0, den = 0, power = 1;
      for (std::size_t k = 0; k < dr.size() && std::abs(power) > 1e-17; ++k, power *= rho) {
        num += power * drsr[k];
        den += power * dr[k];
      }
      f_[std::size_t(g)] = num / den;
    }
  }
  /// ρ whose f is r (clamped to the table's ends, ±0.99).
  double rho(double r) const {
    if (!(r > f_.front())) return rhoAt(0);
    if (!(r < f_.back())) return rhoAt(kSteps - 1);
    const auto hi = std::size_t(std::upper_bound(f_.begin(), f_.end(), r) - f_.begin());
    const double w = (r - f_[hi - 1]) / (f_[hi] - f_[hi - 1]);
    return rhoAt(int(hi) - 1) + w * (rhoAt(int(hi)) - rhoAt(int(hi) - 1));
  }

 private:
  static constexpr int kSteps = 397;  // ρ from −0.99 to 0.99 by 0.005
  static double rhoAt(int g) { return -0.99 + 0.005 * g; }
  std::array<double, kSteps> f_{};
};

struct GlmAccumulator::Sums {
  std::size_t p = 0;  ///< the columns'
  const double *s0 = nullptr, *s1 = nullptr, *s2 = nullptr;
  std::vector<double> own0, own1, own2;  ///< the copies, when some columns are left out
};

GlmAccumulator::Sums GlmAccumulator::sumsOf(const std::vector<std::size_t>& columns) const {
  Sums sums;
  sums.p = columns.size();
  if (columns == allColumns(p_)) {
    sums.s0 = s0_.data();
    sums.s1 = s1_.data();
    sums.s2 = s2_.data();
    return sums;
  }
  const std::size_t v = voxels_.size(), q = columns.size();
  for (auto [own, from] : {std::pair{&sums.own0, &s0_}, {&sums.own1, &s1_}, {&sums.own2, &s2_}}) {
    own->resize(v * q);
    for (std::size_t k = 0; k < v; ++k)
      for (std::size_t c = 0; c < q; ++c) (*own)[k * q + c] = (*from)[k * p_ + columns[c]];
  }
  sums.s0 = sums.own0.data();
  sums.s1 = sums.own1.data();
  sums.s2 = sums.own2.data();
  return sums;
}

GlmFit GlmAccumulator::fit(NoiseModel noise, const ArEstimate& ar) const {
  if (next_ != n_)
    throw Error("the GLM has " + std::to_string(next_) + " of the run's " + std::to_string(n_) +
                " time points");
  return fitRows(noise, ar, allColumns(p_));
}

GlmFit GlmAccumulator::fitRows(NoiseModel noise, const ArEstimate& ar,
                               const std::vector<std::size_t>& columns) const {
  const int arBins = ar.bins;
  const std::int64_t n = next_;
  const std::size_t q = columns.size();
  checkLongEnough(n, q);
  const Matrix x = designMatrix(*design_, n, columns);
  if (growing_) checkFullRank(*design_, columns, x);  // a fixed design was checked at the start
  const Sums sums = sumsOf(columns);
  if (ar.given && ar.given->size() != voxels_.size())
    throw Error("the GLM was given " + std::to_string(ar.given->size()) +
                " AR(1) coefficients for " + std::to_string(voxels_.size()) + " voxels");
  const auto p = Eigen::Index(q);
  const Matrix gram = x.transpose() * x;
  // Σ_{t≥1} x_t x_{t−1}ᵀ, and the last row (the whitened sums leave it out of one term).
  const Matrix lagged = x.bottomRows(n - 1).transpose() * x.topRows(n - 1);
  const Vector last = x.row(n - 1).transpose();
  const Matrix olsInverse = gram.ldlt().solve(Matrix::Identity(p, p));
  // The correction's table costs O(n³) (the residual-forming matrix): made only when used.
  const std::optional<ArBiasCorrection> correction =
      noise == NoiseModel::Ar1 && ar.correctBias && !ar.given
          ? std::optional<ArBiasCorrection>(std::in_place, x, olsInverse)
          : std::nullopt;
  GlmFit fit;
  fit.regressors = q;
  fit.timePoints = n;
  fit.noise = noise;
  fit.voxels = voxels_;
  const std::size_t v = voxels_.size();
  fit.beta.assign(v * q, 0);
  fit.sigma2.assign(v, 0);
  fit.rho.assign(v, 0);
  fit.mean.assign(v, 0);
  fit.bin.assign(v, 0);
  const double dof = fit.degreesOfFreedom();
  std::size_t constantColumn = q;
  for (std::size_t c = 0; c < q; ++c)
    if (design_->kinds[columns[c]] == ColumnKind::Constant) constantColumn = c;

  // OLS at every voxel, and its residuals' lag-1 autocorrelation.
  std::vector<double> rhoOf(v, 0);
  parallel::forRanges(std::size_t{0}, v, std::size_t{1024}, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const Eigen::Map<const Vector> s0(&sums.s0[k * q], p), s1(&sums.s1[k * q], p),
          s2(&sums.s2[k * q], p);
      const Vector beta = olsInverse * s0;
      const double rss = std::max(0.0, q0_[k] - beta.dot(s0));
      Eigen::Map<Vector>(&fit.beta[k * q], p) = beta;
      fit.sigma2[k] = rss / dof;
      fit.mean[k] = float(double(first_[k]) +
                          (constantColumn < q ? sums.s0[k * q + constantColumn] : 0) / double(n));
      if (noise == NoiseModel::Ar1 && ar.given) {
        rhoOf[k] = (*ar.given)[k];
      } else if (noise == NoiseModel::Ar1 && rss > 0) {
        const double lag1 = q1_[k] - beta.dot(s1 + s2) + beta.dot(lagged * beta);
        const double r = lag1 / rss;
        const double rho = correction ? correction->rho(r) : r;
        rhoOf[k] = std::isfinite(rho) ? std::clamp(rho, -1.0, 1.0) : 0;
      }
    }
  });
  std::vector<int> binOf(v, 0);
  if (noise == NoiseModel::Ar1) {
    if (ar.smooth && !ar.given) ar.smooth(rhoOf);
    for (std::size_t k = 0; k < v; ++k) {
      const double scaled = rhoOf[k] * arBins;
      binOf[k] =
          std::clamp(int(ar.truncate ? scaled : std::round(scaled)), -arBins + 1, arBins - 1);
    }
  }
  if (!cross_.empty()) {
    std::vector<double> rss(v);
    for (std::size_t k = 0; k < v; ++k) rss[k] = fit.sigma2[k] * dof;
    fit.smoothnessFwhmVoxels =
        smoothness(sums, fit.beta, rss, std::vector<double>(gram.data(), gram.data() + p * p));
  }
  if (noise == NoiseModel::Ols) {
    fit.inverseGram.emplace_back(olsInverse.data(), olsInverse.data() + p * p);
  } else {
    // Per bin: the whitened Gram matrix X̃ᵀX̃ = XᵀX − ρ(L + Lᵀ) + ρ²(XᵀX − x_{n−1}x_{n−1}ᵀ).
    // The bins in use, each numbered once, looked up by bin + arBins (no map in the voxel loop).
    std::vector<int> index(std::size_t(2 * arBins), -1);
    for (int b : binOf) index[std::size_t(b + arBins)] = 0;
    std::vector<Matrix> inverses;
    for (int b = -arBins; b < arBins; ++b) {
      int& i = index[std::size_t(b + arBins)];
      if (i < 0) continue;
      const double r = double(b) / arBins;
      const Matrix whitened =
          gram - r * (lagged + lagged.transpose()) + r * r * (gram - last * last.transpose());
      i = int(inverses.size());
      inverses.push_back(whitened.ldlt().solve(Matrix::Identity(p, p)));
      const Matrix& m = inverses.back();
      fit.inverseGram.emplace_back(m.data(), m.data() + p * p);
    }
    parallel::forRanges(std::size_t{0}, v, std::size_t{1024}, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const double r = double(binOf[k]) / arBins;
        const Eigen::Map<const Vector> s0(&sums.s0[k * q], p), s1(&sums.s1[k * q], p),
            s2(&sums.s2[k * q], p);
        const double yLast = previous_[k];
        // The whitened X̃ᵀỹ and ỹᵀỹ from the same sums.
        const Vector xy = s0 - r * (s1 + s2) + r * r * (s0 - last * yLast);
        const double yy = q0_[k] - 2 * r * q1_[k] + r * r * (q0_[k] - yLast * yLast);
        const auto i = std::uint16_t(index[std::size_t(binOf[k] + arBins)]);
        const Vector beta = inverses[i] * xy;
        Eigen::Map<Vector>(&fit.beta[k * q], p) = beta;
        fit.sigma2[k] = std::max(0.0, yy - beta.dot(xy)) / dof;
        fit.rho[k] = float(r);
        fit.bin[k] = i;
      }
    });
  }
  // The data were the voxel less its first value: the constant's β takes it back.
  if (constantColumn < q)
    for (std::size_t k = 0; k < v; ++k) fit.beta[k * q + constantColumn] += first_[k];
  return fit;
}

std::array<double, 3> GlmAccumulator::smoothness(const Sums& sums, const std::vector<double>& beta,
                                                 const std::vector<double>& rss,
                                                 const std::vector<double>& gramValues) const {
  const std::size_t q = sums.p;
  const auto p = Eigen::Index(q);
  const Eigen::Map<const Matrix> gram(gramValues.data(), p, p);
  // The residuals r = y − Xβ of two voxels: Σ r r' = Σ y y' − β'ᵀXᵀy − βᵀXᵀy' + βᵀXᵀXβ', all
  // from the sums (the data less each voxel's first value leave residuals as they are).
  const std::size_t v = voxels_.size();
  std::vector<double> gramBeta(v * q);  // XᵀXβ' once a voxel, not once a pair
  parallel::forRanges(std::size_t{0}, v, std::size_t{1024}, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      Eigen::Map<Vector>(&gramBeta[k * q], p) = gram * Eigen::Map<const Vector>(&beta[k * q], p);
  });
  std::array<double, 3> sum{0, 0, 0}, count{0, 0, 0};
  for (std::size_t k = 0; k < v; ++k)
    for (std::size_t a = 0; a < 3; ++a) {
      const std::int64_t nk = neighbour_[3 * k + a];
      if (nk < 0) continue;
      const auto n = std::size_t(nk);
      if (!(rss[k] > 0 && rss[n] > 0)) continue;
      const Eigen::Map<const Vector> b0(&beta[k * q], p), b1(&beta[n * q], p),
          xy0(&sums.s0[k * q], p), xy1(&sums.s0[n * q], p), gb1(&gramBeta[n * q], p);
      const double rr = cross_[3 * k + a] - b1.dot(xy0) - b0.dot(xy1) + b0.dot(gb1);
      sum[a] += rr / std::sqrt(rss[k] * rss[n]);
      count[a] += 1;
    }
  std::array<double, 3> fwhm{0, 0, 0};
  for (std::size_t a = 0; a < 3; ++a) {
    const double rho = count[a] > 0 ? sum[a] / count[a] : 0;
    if (rho > 0 && rho < 1) fwhm[a] = std::sqrt(-2 * std::log(2.0) / std::log(rho));
  }
  return fwhm;
}

double pFromZ(double z) {
  if (!std::isfinite(z)) return z > 0 ? 0 : 1;
  return boost::math::cdf(boost::math::complement(boost::math::normal(), z));
}

double zFromT(double t, double dof) {
  if (!std::isfinite(t)) return t;
  const boost::math::students_t student(dof);
  // The tail beyond |t|, and z with the same tail (a small tail's quantile, not 1 − cdf).
  const double tail = boost::math::cdf(boost::math::complement(student, std::abs(t)));
  if (tail <= 0) return t > 0 ? 38.0 : -38.0;  // beyond double's smallest tail (z ≈ 38.5)
  const double z = boost::math::quantile(boost::math::complement(boost::math::normal(), tail));
  return t >= 0 ? z : -z;
}

namespace {

/// zFromT at one dof for a map's voxels: exact on a table of |t| (step 1/256 up to 12), linear
/// between its entries (z(t) is nearly straight: the error is under 1e-6 there), exact beyond.
/// Boost's t tail and normal quantile cost about 1 µs a voxel; the viewer's model panel makes a
/// contrast's maps while the user waits (250 000 voxels of an fMRIPrep run: 260 ms, now 10).
class ZFromTTable {
 public:
  explicit ZFromTTable(double dof) : dof_(dof) {
    for (std::size_t i = 0; i < z_.size(); ++i) z_[i] = zFromT(double(i) * kStep, dof);
  }
  double operator()(double t) const {
    const double a = std::abs(t) / kStep;
    if (!(a < double(z_.size() - 1))) return zFromT(t, dof_);
    const auto i = std::size_t(a);
    const double z = z_[i] + (z_[i + 1] - z_[i]) * (a - double(i));
    return t < 0 ? -z : z;
  }

 private:
  static constexpr double kStep = 1.0 / 256;
  double dof_;
  std::array<double, 12 * 256 + 1> z_{};
};

}  // namespace

ContrastMaps contrastMaps(const GlmFit& fit, const std::vector<double>& weights) {
  if (weights.size() != fit.regressors)
    throw Error("a contrast of " + std::to_string(weights.size()) + " weights for " +
                std::to_string(fit.regressors) + " regressors");
  const auto p = Eigen::Index(fit.regressors);
  const Eigen::Map<const Vector> c(weights.data(), p);
  std::vector<double> cGc;  // c (X̃ᵀX̃)⁻¹ cᵀ per bin
  for (const std::vector<double>& g : fit.inverseGram)
    cGc.push_back(c.dot(Eigen::Map<const Matrix>(g.data(), p, p) * c));
  const std::size_t v = fit.voxels.size();
  ContrastMaps m;
  for (auto* map : {&m.effect, &m.variance, &m.t, &m.z, &m.p, &m.percentSignalChange})
    map->assign(v, 0);
  const double dof = fit.degreesOfFreedom();
  const ZFromTTable zOfT(dof);
  parallel::forRanges(std::size_t{0}, v, std::size_t{256}, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const double effect = dot(&fit.beta[k * fit.regressors], c);
      const double variance = fit.sigma2[k] * cGc[fit.bin[k]];
      const double t = variance > 0 ? effect / std::sqrt(variance) : 0;
      const double z = zOfT(t);
      m.effect[k] = float(effect);
      m.variance[k] = float(variance);
      m.t[k] = float(t);
      m.z[k] = float(z);
      m.p[k] = float(pFromZ(z));
      m.percentSignalChange[k] = fit.mean[k] > 0 ? float(100 * effect / fit.mean[k]) : 0.0f;
    }
  });
  return m;
}

ContrastMaps fContrastMaps(const GlmFit& fit, const std::vector<std::vector<double>>& rows) {
  const auto q = Eigen::Index(rows.size());
  const auto p = Eigen::Index(fit.regressors);
  Matrix c(q, p);
  for (Eigen::Index r = 0; r < q; ++r) {
    if (rows[std::size_t(r)].size() != fit.regressors)
      throw Error("an F contrast's row of " + std::to_string(rows[std::size_t(r)].size()) +
                  " weights for " + std::to_string(fit.regressors) + " regressors");
    c.row(r) = Eigen::Map<const Vector>(rows[std::size_t(r)].data(), p).transpose();
  }
  // (C (X̃ᵀX̃)⁻¹ Cᵀ)⁻¹ per AR bin; rows that are combinations of each other leave it singular.
  std::vector<Matrix> inverse;
  for (const std::vector<double>& g : fit.inverseGram) {
    const Matrix m = c * Eigen::Map<const Matrix>(g.data(), p, p) * c.transpose();
    const Eigen::LDLT<Matrix> ldlt(m);
    if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 1e-12 * m.trace())
      throw Error("an F contrast's rows are not independent (one is a combination of the others)");
    inverse.push_back(ldlt.solve(Matrix::Identity(q, q)));
  }
  const std::size_t v = fit.voxels.size();
  ContrastMaps m;
  m.rows = std::size_t(q);
  for (auto* map : {&m.effect, &m.f, &m.z, &m.p, &m.percentSignalChange}) map->assign(v, 0);
  const double dof = fit.degreesOfFreedom();
  const boost::math::fisher_f distribution(double(q), dof);
  parallel::forRanges(std::size_t{0}, v, std::size_t{256}, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const Vector effect = c * Eigen::Map<const Vector>(&fit.beta[k * fit.regressors], p);
      const double f = fit.sigma2[k] > 0
                           ? effect.dot(inverse[fit.bin[k]] * effect) / (double(q) * fit.sigma2[k])
                           : 0;
      const double tail = f > 0 ? boost::math::cdf(boost::math::complement(distribution, f)) : 1;
      // z with the same upper tail; a tail past double's smallest, z's largest (as zFromT).
      const double z =
          tail >= 1   ? 0
          : tail <= 0 ? 38.0
                      : boost::math::quantile(boost::math::complement(boost::math::normal(), tail));
      const double rms = effect.norm() / std::sqrt(double(q));
      m.effect[k] = float(rms);
      m.f[k] = float(f);
      m.z[k] = float(z);
      m.p[k] = float(tail);
      m.percentSignalChange[k] = fit.mean[k] > 0 ? float(100 * rms / fit.mean[k]) : 0.0f;
    }
  });
  return m;
}

}  // namespace boldray::model
