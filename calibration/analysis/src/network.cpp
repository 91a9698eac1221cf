#include "microplast/analysis/network.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "microplast/support/error.hpp"

namespace microplast::analysis {

std::array<double, 4> snapshot_box(const ContactSnapshot& s) {
  const std::string src = s.source.empty() ? "(snapshot)" : s.source;
  auto it = s.meta.find("box");
  if (it == s.meta.end()) throw InputError(src, "box", "header comment '# box: x0 x1 y0 y1' is missing");
  std::istringstream in(it->second);
  std::array<double, 4> b{};
  for (double& v : b)
    if (!(in >> v) || !std::isfinite(v)) throw InputError(src, "box", "'" + it->second + "' is not four numbers x0 x1 y0 y1");
  if (!(b[1] > b[0] && b[3] > b[2])) throw InputError(src, "box", "'" + it->second + "' needs x1 > x0 and y1 > y0");
  return b;
}

double poisson_from_k2d_g(double K2d, double G) {
  const double K = K2d - G / 3.0;  // K_2d = K + G/3 (plane strain)
  return (3 * K - 2 * G) / (2 * (3 * K + G));
}

namespace {
struct Geometry {
  std::size_t i, j;  // particle indices
  double nx, ny, l;
  bool sliding;
};

// 2x2 symmetric stress increment (tension positive) from the dof vector of all particles.
std::array<double, 3> stress_increment(const std::vector<Geometry>& g, const std::vector<double>& u, double k_n,
                                       double k_t, double area, bool sliding_free) {
  double s11 = 0, s22 = 0, s12 = 0;
  for (const auto& c : g) {
    const double tx = -c.ny, ty = c.nx;
    const double* a = &u[3 * c.i];
    const double* b = &u[3 * c.j];
    const double dx = b[0] - a[0] - (a[2] + b[2]) * tx, dy = b[1] - a[1] - (a[2] + b[2]) * ty;
    const double dn = c.nx * dx + c.ny * dy, dt = tx * dx + ty * dy;
    const double kt = c.sliding && sliding_free ? 0.0 : k_t;
    const double fx = k_n * dn * c.nx + kt * dt * tx, fy = k_n * dn * c.ny + kt * dt * ty;
    s11 += fx * c.l * c.nx;
    s22 += fy * c.l * c.ny;
    s12 += 0.5 * (fx * c.l * c.ny + fy * c.l * c.nx);
  }
  return {s11 / area, s22 / area, s12 / area};
}
}  // namespace

NetworkModuli network_moduli(const ContactSnapshot& snap, const std::vector<Particle>& particles,
                             const NetworkOptions& o) {
  NetworkModuli m;
  const std::string src = snap.source.empty() ? "(snapshot)" : snap.source;
  const auto box = snapshot_box(snap);
  m.area = (box[1] - box[0]) * (box[3] - box[2]);
  std::unordered_map<std::int64_t, std::size_t> index;
  double dmax = 0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    index[particles[k].id] = k;
    dmax = std::max(dmax, 2 * particles[k].r);
  }
  const double layer = o.boundary_layer > 0 ? o.boundary_layer : dmax;
  std::vector<Geometry> geo;
  for (std::size_t r = 0; r < snap.contacts.size(); ++r) {
    const auto& c = snap.contacts[r];
    auto a = index.find(c.id_i), b = index.find(c.id_j);
    if (a == index.end() || b == index.end())
      throw InputError(src, "id_i/id_j", "contact row " + std::to_string(r + 1) + " names a particle absent from the particle file");
    const double al = c.alpha_deg * std::numbers::pi / 180.0;
    geo.push_back({a->second, b->second, std::cos(al), std::sin(al), c.branch_length, c.sliding});
    m.sliding += c.sliding ? 1 : 0;
  }
  m.contacts = geo.size();
  const std::size_t np = particles.size();
  // free dof numbering
  std::vector<long> dof(np, -1);
  std::size_t nfree = 0;
  const double xc = 0.5 * (box[0] + box[1]), yc = 0.5 * (box[2] + box[3]);
  for (std::size_t k = 0; k < np; ++k) {
    const auto& p = particles[k];
    const bool boundary = p.x - box[0] < layer || box[1] - p.x < layer || p.y - box[2] < layer || box[3] - p.y < layer;
    if (boundary) ++m.boundary_particles;
    else dof[k] = static_cast<long>(nfree++);
  }
  m.free_particles = nfree;
  for (bool sliding_free : {false, true}) {
  // Stiffness of the free dofs (3 per particle: u_x, u_y, w = r * theta).
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(geo.size() * 36 + 3 * nfree);
  auto element = [&](const Geometry& c, std::array<double, 6>& bn, std::array<double, 6>& bt) {
    const double tx = -c.ny, ty = c.nx;
    bn = {-c.nx, -c.ny, 0, c.nx, c.ny, 0};
    bt = {-tx, -ty, -1, tx, ty, -1};
  };
  for (const auto& c : geo) {
    std::array<double, 6> bn{}, bt{};
    element(c, bn, bt);
    const double kt = c.sliding && sliding_free ? 0.0 : o.k_t;
    const long base[2] = {dof[c.i], dof[c.j]};
    for (int a = 0; a < 6; ++a) {
      if (base[a / 3] < 0) continue;
      for (int b = 0; b < 6; ++b) {
        if (base[b / 3] < 0) continue;
        const double k = o.k_n * bn[a] * bn[b] + kt * bt[a] * bt[b];
        if (k != 0) trip.emplace_back(3 * base[a / 3] + a % 3, 3 * base[b / 3] + b % 3, k);
      }
    }
  }
  const double reg = o.regularisation * o.k_n;
  for (std::size_t k = 0; k < 3 * nfree; ++k) trip.emplace_back(k, k, reg);
  Eigen::SparseMatrix<double> K(3 * nfree, 3 * nfree);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(K);
  if (solver.info() != Eigen::Success) throw std::runtime_error("network_moduli: factorisation of the contact stiffness failed");

  auto moduli_for = [&](double e11, double e22, bool relaxed) {
    std::vector<double> u(3 * np, 0.0);
    for (std::size_t k = 0; k < np; ++k) {
      u[3 * k] = e11 * (particles[k].x - xc);
      u[3 * k + 1] = e22 * (particles[k].y - yc);
    }
    if (relaxed && nfree > 0) {
      // K_ff d_f = -K_fb d_b + reg * d_f(affine): the force on the free dofs from the affine boundary
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(3 * nfree);
      for (const auto& c : geo) {
        std::array<double, 6> bn{}, bt{};
        element(c, bn, bt);
        const double kt = c.sliding && sliding_free ? 0.0 : o.k_t;
        const long base[2] = {dof[c.i], dof[c.j]};
        const std::size_t pid[2] = {c.i, c.j};
        for (int a = 0; a < 6; ++a) {
          if (base[a / 3] < 0) continue;
          for (int b = 0; b < 6; ++b) {
            if (base[b / 3] >= 0) continue;
            const double k = o.k_n * bn[a] * bn[b] + kt * bt[a] * bt[b];
            rhs[3 * base[a / 3] + a % 3] -= k * u[3 * pid[b / 3] + b % 3];
          }
        }
      }
      for (std::size_t k = 0; k < np; ++k)
        if (dof[k] >= 0)
          for (int d = 0; d < 3; ++d) rhs[3 * dof[k] + d] += reg * u[3 * k + d];
      const Eigen::VectorXd x = solver.solve(rhs);
      for (std::size_t k = 0; k < np; ++k)
        if (dof[k] >= 0)
          for (int d = 0; d < 3; ++d) u[3 * k + d] = x[3 * dof[k] + d];
    }
    return stress_increment(geo, u, o.k_n, o.k_t, m.area, sliding_free);
  };
  for (bool relaxed : {false, true}) {
    const auto iso = moduli_for(1.0, 1.0, relaxed);     // eps_v = 2
    const auto dev = moduli_for(1.0, -1.0, relaxed);    // eps_1 - eps_3 = 2
    const double K2d = 0.5 * (iso[0] + iso[1]) / 2.0;
    const double G = (dev[0] - dev[1]) / (2.0 * 2.0);
    if (relaxed && sliding_free) { m.K2d_sliding_free = K2d; m.G_sliding_free = G; m.nu_sliding_free = poisson_from_k2d_g(K2d, G); }
    else if (relaxed) { m.K2d = K2d; m.G = G; m.nu = poisson_from_k2d_g(K2d, G); }
    else if (!sliding_free) { m.K2d_affine = K2d; m.G_affine = G; m.nu_affine = poisson_from_k2d_g(K2d, G); }
  }
  }
  return m;
}

}  // namespace microplast::analysis
