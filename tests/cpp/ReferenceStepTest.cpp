// Regression check of the optimised fluid update: FluidCore::step against a straightforward (slow) version of
// the same update written out here, stage by stage, the way the core computed it before it was optimised
// (flag tests in every loop, one pass per stage, serial sums). The two must agree to round-off over many
// updates of a moving packing, with a drained wall (mirror images with held pressures) and both pressure laws,
// the cell-volume constraint included (its plain form reads the box's volume as a product of its extents).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "Scenes.hpp"
#include "SolidFraction.hpp"
#include "StrainFit.hpp"
#include "WettedArea.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {

struct Reference {
    std::vector<double> pressure, increment, phi;
    std::vector<Vec3> ballForce, wallForce;
    long substeps = 0, sparse = 0;
};

Mat3 referenceSolve(double n, const Vec3& sx, const Vec3& su, const Mat3& sxx, const Mat3& sux, Mat3& g, Vec3& c, Vec3& m) {
    c = sx / n;
    m = su / n;
    const Mat3 scatter = sxx - n * c * c.transpose();
    const Mat3 cross = sux - n * m * c.transpose();
    bool degenerate;
    const Mat3 inv = scatterInverse(scatter, 1e-6, degenerate);
    g = cross * inv;
    return inv;
}

// Half the change of log det of the points' weighted scatter from x to x + u, point by point about the
// weighted centroids: the scatter grows by D = sum w (x~ u~^T + u~ x~^T + u~ u~^T); with S0 = L L^T,
// log det(S1 / S0) is the sum of log1p of the eigenvalues of L^-1 D L^-T (a route of its own to the core's
// invariants).
double logVolumeChange(const std::vector<Vec3>& x, const std::vector<Vec3>& u, const std::vector<double>& w) {
    Vec3 cx = Vec3::Zero(), cu = Vec3::Zero();
    double total = 0;
    for (double wi : w) total += wi;
    for (size_t i = 0; i < x.size(); ++i) {
        cx += w[i] * x[i] / total;
        cu += w[i] * u[i] / total;
    }
    Mat3 s0 = Mat3::Zero(), d = Mat3::Zero();
    for (size_t i = 0; i < x.size(); ++i) {
        const Vec3 xt = x[i] - cx, ut = u[i] - cu;
        s0 += w[i] * xt * xt.transpose();
        d += w[i] * (xt * ut.transpose() + ut * xt.transpose() + ut * ut.transpose());
    }
    const Eigen::LLT<Mat3> llt(s0);
    const Mat3 linv = llt.matrixL().solve(Mat3::Identity());
    const Mat3 m = linv * d * linv.transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (m + m.transpose()));
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += std::log1p(eig.eigenvalues()[k]);
    return 0.5 * sum;
}

// One update from refPos to pos, on the candidate lists the core used (links().start / other), with pressures p.
Reference referenceStep(const FluidCore& core, const std::vector<Vec3>& refPos, const std::vector<Vec3>& pos,
                        const std::vector<Vec3>& refWallPos, const std::vector<Vec3>& wallPos, std::vector<double> p, double dt) {
    const Parameters& P = core.parameters();
    const std::vector<double>& r = core.radii();
    // The sphere radii as SphereRadius.hpp defines them, computed here on their own.
    std::vector<double> rho(r.size());
    double meanR = 0;
    for (double ri : r) meanR += ri / double(r.size());
    for (size_t i = 0; i < r.size(); ++i)
        rho[i] = P.sphereRadius == SphereRadiusRule::Ball ? P.sphereFactor * r[i] : r[i] + (P.sphereFactor - 1) * meanR;
    // The fit's weights, each ball's volume over the largest one's, and the mean of them for a wall member.
    const double rMax = *std::max_element(r.begin(), r.end());
    std::vector<double> weight(r.size());
    double wallWeight = 0;
    for (size_t i = 0; i < r.size(); ++i) {
        weight[i] = std::pow(r[i] / rMax, 3);
        wallWeight += weight[i] / double(r.size());
    }
    std::vector<Wall> walls = core.walls();
    const SphereLinks& C = core.links();
    const Index n = Index(pos.size());
    const size_t nw = walls.size();
    std::vector<Vec3> disp(n), wd(nw);
    for (Index i = 0; i < n; ++i) disp[i] = pos[i] - refPos[i];
    for (size_t w = 0; w < nw; ++w) {
        wd[w] = wallPos[w] - refWallPos[w];
        walls[w].position = wallPos[w];
    }
    // Membership.
    const size_t m = C.other.size();
    std::vector<double> dist(m);
    std::vector<char> link(m), member(m);
    for (Index a = 0; a < n; ++a)
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k) {
            const Index b = C.other[k];
            dist[k] = (pos[a] - pos[b]).norm();
            const double mid = (pos[a] - pos[b] - 0.5 * (disp[a] - disp[b])).norm();
            link[k] = mid < std::max(rho[a] + r[b], rho[b] + r[a]);
            member[k] = mid < rho[a] + r[b];
        }
    std::vector<std::vector<Index>> wallOf(n);
    std::vector<std::vector<double>> wallDist(n);
    std::vector<std::vector<Vec3>> foot(n), outward(n);
    for (Index a = 0; a < n; ++a)
        for (size_t w = 0; w < nw; ++w) {
            Wall half = walls[w];
            half.position -= 0.5 * wd[w];
            const Vec3 xMid = pos[a] - 0.5 * disp[a];
            if ((half.closestPoint(xMid) - xMid).norm() >= rho[a]) continue;
            const Vec3 ft = walls[w].closestPoint(pos[a]);
            wallOf[a].push_back(Index(w));
            wallDist[a].push_back((ft - pos[a]).norm());
            foot[a].push_back(ft);
            outward[a].push_back(-walls[w].normal);  // planes only in this test
        }
    auto cuts = [&](Index b, Index w) { return std::find(wallOf[b].begin(), wallOf[b].end(), w) != wallOf[b].end(); };
    // Strain fit.
    Reference out;
    out.increment.resize(n);
    std::vector<Mat3> inverse(n);
    std::vector<Vec3> centroid(n);
    std::vector<bool> sparse(n);
    for (Index a = 0; a < n; ++a) {
        const Vec3 origin = pos[a] - disp[a];
        double cnt = weight[a];
        Vec3 sx = Vec3::Zero(), su = weight[a] * disp[a];
        Mat3 sxx = Mat3::Zero(), sux = Mat3::Zero();
        std::vector<Vec3> xs{Vec3::Zero()}, us{disp[a]};
        std::vector<double> ws{weight[a]};
        auto add = [&](const Vec3& x, const Vec3& u, double w) {
            cnt += w;
            sx += w * x;
            su += w * u;
            sxx.noalias() += w * x * x.transpose();
            sux.noalias() += w * u * x.transpose();
            xs.push_back(x);
            us.push_back(u);
            ws.push_back(w);
        };
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k)
            if (member[k]) add(pos[C.other[k]] - disp[C.other[k]] - origin, disp[C.other[k]], weight[C.other[k]]);
        Mat3 g;
        Vec3 c, md;
        inverse[a] = referenceSolve(cnt, sx, su, sxx, sux, g, c, md);
        centroid[a] = c;
        if (!wallOf[a].empty()) {
            for (size_t j = 0; j < wallOf[a].size(); ++j) {
                const Vec3& nrm = outward[a][j];
                const Vec3& dw = wd[wallOf[a][j]];
                const Vec3 x = foot[a][j] - dw - origin;
                const Vec3 fitted = md + g * (x - c);
                add(x, nrm.dot(dw) * nrm + fitted - nrm.dot(fitted) * nrm, wallWeight);
            }
            referenceSolve(cnt, sx, su, sxx, sux, g, c, md);
        }
        out.increment[a] = logVolumeChange(xs, us, ws);
        // Sparse (StrainFit.hpp): degenerate, fewer than six points or six effective ones, or too flat a set.
        double total = 0, squares = 0;
        for (double wi : ws) total += wi, squares += wi * wi;
        Vec3 cw = Vec3::Zero();
        for (size_t i = 0; i < xs.size(); ++i) cw += ws[i] * xs[i] / total;
        Mat3 scatter = Mat3::Zero();
        for (size_t i = 0; i < xs.size(); ++i) scatter += ws[i] * (xs[i] - cw) * (xs[i] - cw).transpose();
        bool degenerate;
        scatterInverse(scatter, 1e-6, degenerate);
        const double third = scatter.trace() / 3;
        sparse[a] = degenerate || xs.size() < 6 || total * total < 6 * squares ||
                    scatter.determinant() < 0.01 * third * third * third;
    }
    // A sparse sphere takes the mean of its linked non-sparse spheres' values (kept if it has none).
    auto borrow = [&](auto& value) {
        const auto own = value;
        for (Index a = 0; a < n; ++a) {
            if (!sparse[a]) continue;
            typename std::decay_t<decltype(value)>::value_type sum = own[a] * 0.0;
            long count = 0;
            for (Index k = C.start[a]; k < C.start[a + 1]; ++k)
                if (link[k] && !sparse[C.other[k]]) sum += own[C.other[k]], ++count;
            if (count) value[a] = sum / double(count);
        }
    };
    borrow(out.increment);
    out.sparse = std::count(sparse.begin(), sparse.end(), true);
    // Solid fraction, pressure law, undrained term.
    out.phi.resize(n);
    std::vector<double> modulus(n);
    for (Index a = 0; a < n; ++a) {
        double solid = sphereVolume(r[a]);
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k)
            if (member[k]) solid += lensVolume(rho[a], r[C.other[k]], dist[k]);
        double wet = sphereVolume(rho[a]);
        for (double l : wallDist[a]) wet -= capVolume(rho[a], l);
        out.phi[a] = std::clamp(solid / std::max(wet, solid), 1e-3, 1.0);
        modulus[a] = P.pressureLaw == PressureLawKind::Porosity ? P.fluidModulus / std::max(1.0 - out.phi[a], 0.01) : P.fluidModulus;
        p[a] -= modulus[a] * out.increment[a];
    }
    // Darcy exchange.
    auto weightOf = [](double d, double ra, double rb) { return pi * ra * rb / std::max(d, 0.5 * (ra + rb)); };
    std::vector<double> cond(m);
    struct Image {
        Index a, b;
        double c, held, sign;
    };
    std::vector<Image> images;
    double volume = 0, moment = 0;
    for (Index a = 0; a < n; ++a) {
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k) {
            cond[k] = link[k] ? weightOf(dist[k], r[a], r[C.other[k]]) : 0.0;
            moment += cond[k] * dist[k] * dist[k];
        }
        for (size_t j = 0; j < wallOf[a].size(); ++j) {
            const Wall& w = walls[wallOf[a][j]];
            auto image = [&](Index b) {
                const double lb = (foot[a][j] - pos[b]).dot(outward[a][j]);
                const double d = (pos[a] - (pos[b] + 2 * lb * outward[a][j])).norm();
                if (d >= std::max(rho[a] + r[b], rho[b] + r[a])) return;
                const double c = weightOf(d, r[a], r[b]);
                moment += c * d * d;
                if (!w.drained && b == a) return;
                images.push_back({a, b, c, w.drained ? 2 * w.drainedPressure : 0.0, w.drained ? -1.0 : 1.0});
            };
            image(a);
            for (Index k = C.start[a]; k < C.start[a + 1]; ++k)
                if (cuts(C.other[k], wallOf[a][j])) image(C.other[k]);
        }
        volume += sphereVolume(rho[a]);
    }
    const double kappa = P.darcyMobility() * (6 * volume / moment) / core.disorderRatio();
    std::vector<double> rate(n), sumC(n, 0.0);
    double extent = 0;
    for (Index a = 0; a < n; ++a) {
        rate[a] = modulus[a] / sphereVolume(rho[a]);
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k) sumC[a] += (cond[k] *= kappa);
    }
    for (auto& im : images) sumC[im.a] += (im.c *= kappa);
    for (Index a = 0; a < n; ++a) extent = std::max(extent, 2 * rate[a] * sumC[a]);
    out.substeps = std::max<long>(1, long(std::ceil(dt / (0.5 * (2 / extent)))));
    const double h = dt / double(out.substeps);
    for (long s = 0; s < out.substeps; ++s) {
        std::vector<double> flow(n, 0.0), next(n);
        for (Index a = 0; a < n; ++a)
            for (Index k = C.start[a]; k < C.start[a + 1]; ++k) flow[a] += cond[k] * (p[C.other[k]] - p[a]);
        for (const auto& im : images) flow[im.a] += im.c * (im.held + im.sign * p[im.b] - p[im.a]);
        for (Index a = 0; a < n; ++a) next[a] = p[a] + h * rate[a] * flow[a];
        p = next;
    }
    out.pressure = p;
    // Pore forces (consistent model).
    std::vector<Vec3> grad(n);
    out.ballForce.resize(n);
    for (Index a = 0; a < n; ++a) {
        const Vec3 origin = pos[a] - disp[a];
        Vec3 mom = weight[a] * p[a] * (-centroid[a]);
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k)
            if (member[k]) mom += weight[C.other[k]] * p[C.other[k]] * (pos[C.other[k]] - disp[C.other[k]] - origin - centroid[a]);
        grad[a] = inverse[a] * mom;
    }
    // A sparse sphere's gradient: the weighted least-squares plane u = c + g . x through its linked non-sparse
    // spheres' pressures at their reference centres (no gradient with fewer than four), solved here as the
    // full 4x4 normal equations rather than about the centroid (positions in units of the sphere's radius, so
    // that the constant's and the gradient's columns are of one size).
    for (Index a = 0; a < n; ++a) {
        if (!sparse[a]) continue;
        Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
        Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
        long count = 0;
        for (Index k = C.start[a]; k < C.start[a + 1]; ++k) {
            const Index b = C.other[k];
            if (!link[k] || sparse[b]) continue;
            Eigen::Vector4d row;
            row << 1.0, (pos[b] - disp[b] - (pos[a] - disp[a])) / rho[a];
            normal += weight[b] * row * row.transpose();
            rhs += weight[b] * p[b] * row;
            ++count;
        }
        grad[a] = count < 4 ? Vec3::Zero() : Vec3(normal.ldlt().solve(rhs).tail<3>() / rho[a]);
    }
    for (Index a = 0; a < n; ++a) out.ballForce[a] = -(sphereVolume(r[a]) / out.phi[a]) * grad[a];
    std::vector<Vec3> inward(nw);
    for (size_t w = 0; w < nw; ++w) inward[w] = walls[w].normal;
    std::vector<double> area;
    computeWettedAreas(walls, inward, pos, r, area);
    std::vector<double> weighted(nw, 0.0), discs(nw, 0.0);
    for (Index a = 0; a < n; ++a)
        for (size_t j = 0; j < wallOf[a].size(); ++j) {
            const double l = wallDist[a][j], disc = pi * (rho[a] * rho[a] - l * l);
            weighted[wallOf[a][j]] += disc * (p[a] + grad[a].dot(foot[a][j] - pos[a]));
            discs[wallOf[a][j]] += disc;
        }
    out.wallForce.assign(nw, Vec3::Zero());
    for (size_t w = 0; w < nw; ++w)
        if (discs[w] > 0) out.wallForce[w] = -((walls[w].drained ? walls[w].drainedPressure : weighted[w] / discs[w]) * area[w]) * inward[w];
    // A drained wall's layer: what the wall does not take goes to the balls that cut it, by their discs.
    for (Index a = 0; a < n; ++a)
        for (size_t j = 0; j < wallOf[a].size(); ++j) {
            const Index w = wallOf[a][j];
            if (!walls[w].drained || !(discs[w] > 0)) continue;
            const double l = wallDist[a][j], disc = pi * (rho[a] * rho[a] - l * l);
            out.ballForce[a] -= ((weighted[w] / discs[w] - walls[w].drainedPressure) * area[w] * disc / discs[w]) * inward[w];
        }
    return out;
}

// The cell-volume constraint written out for the box of boxWalls (order -x +x -y +y -z +z), whose volume and
// face areas are products of its extents: shift every pressure so that the strain term moves the volume-weighted
// mean by -Ew dV/V (paper law) or the pore-volume-weighted mean by -(Ew / n_cell) dV/V (porosity law).
void referenceConstraint(const Parameters& params, const std::vector<Wall>& walls, const std::vector<Vec3>& refWallPos,
                         const std::vector<Vec3>& wallPos, const std::vector<double>& r, Reference& out) {
    auto extents = [](const std::vector<Vec3>& w) {
        return Vec3(w[1][0] - w[0][0], w[3][1] - w[2][1], w[5][2] - w[4][2]);
    };
    const Vec3 before = extents(refWallPos), now = extents(wallPos);
    const double v0 = before.prod(), v1 = now.prod(), strain = (v1 - v0) / v0;
    double sumW = 0, sumWE = 0, sumWN = 0;
    for (size_t a = 0; a < r.size(); ++a) {
        const double w = r[a] * r[a] * r[a];
        sumW += w;
        sumWE += w * out.increment[a];
        sumWN += w * std::max(1.0 - out.phi[a], 0.01);
    }
    const double nCell = std::max(1.0 - 4.0 / 3.0 * M_PI * sumW / v1, 0.01);
    const double shift = params.pressureLaw == PressureLawKind::Paper ? -params.fluidModulus * (strain - sumWE / sumW)
                                                                      : -params.fluidModulus * (strain / nCell - sumWE / sumWN);
    for (double& p : out.pressure) p += shift;
    for (size_t w = 0; w < walls.size(); ++w) {
        const int axis = int(w / 2);
        const double area = now.prod() / now[axis];
        if (!walls[w].drained) out.wallForce[w] -= (shift * area) * walls[w].normal;
    }
}

double maxRelative(const std::vector<double>& a, const std::vector<double>& b) {
    double scale = 0, diff = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        scale = std::max(scale, std::abs(b[i]));
        diff = std::max(diff, std::abs(a[i] - b[i]));
    }
    return scale > 0 ? diff / scale : diff;
}
double maxRelative(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double scale = 0, diff = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        scale = std::max(scale, b[i].norm());
        diff = std::max(diff, (a[i] - b[i]).norm());
    }
    return scale > 0 ? diff / scale : diff;
}

// (pressure law, sphere-radius rule, relative spread of the radii)
class ReferenceStep : public ::testing::TestWithParam<std::tuple<PressureLawKind, SphereRadiusRule, double>> {};

}  // namespace

TEST_P(ReferenceStep, OptimisedUpdateMatchesTheStraightforwardOneToRoundOff) {
    BoxScene s = boxScene(700, 0.005, 0.58, Vec3(1, 1, 1.5), 11, std::get<2>(GetParam()));
    s.walls[5].drained = true;  // the top: mirror images with held pressures
    s.walls[5].drainedPressure = 500;
    Parameters params = paperParameters();
    params.pressureLaw = std::get<0>(GetParam());
    params.sphereRadius = std::get<1>(GetParam());
    FluidCore core(params);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    std::vector<Vec3> pos = s.packing.positions, wallPos = wallPositions(s.walls);
    std::mt19937_64 gen(5);
    std::normal_distribution<double> noise(0, 2e-4 * 0.005);
    const Vec3 centre = 0.5 * (s.lo + s.hi);
    const double dt = 5e-5;  // several Darcy sub-steps per update
    double worstP = 0, worstF = 0, worstW = 0, worstE = 0, worstPhi = 0;
    long substeps = 0, sparse = 0;
    for (int update = 0; update < 12; ++update) {
        const std::vector<Vec3> refPos = core.referencePositions(), refWallPos = core.referenceWallPositions();
        const std::vector<double> before = core.pressures();
        for (auto& x : pos) {
            x = centre + (1 - 2e-5) * (x - centre);
            for (int c = 0; c < 3; ++c) x[c] += noise(gen);
        }
        for (auto& x : wallPos) x = centre + (1 - 2e-5) * (x - centre);
        core.step(pos, wallPos, dt);
        Reference ref = referenceStep(core, refPos, pos, refWallPos, wallPos, before, dt);
        if (update > 0) referenceConstraint(params, s.walls, refWallPos, wallPos, s.packing.radii, ref);  // the first records V
        EXPECT_EQ(core.diagnostics().substeps, ref.substeps);
        EXPECT_EQ(core.diagnostics().sparseSpheres, ref.sparse);
        sparse = std::max(sparse, ref.sparse);
        substeps = ref.substeps;
        worstP = std::max(worstP, maxRelative(core.pressures(), ref.pressure));
        worstF = std::max(worstF, maxRelative(core.ballForces(), ref.ballForce));
        worstW = std::max(worstW, maxRelative(core.wallForces(), ref.wallForce));
        worstE = std::max(worstE, maxRelative(core.volumetricIncrements(), ref.increment));
        worstPhi = std::max(worstPhi, maxRelative(core.solidFractions(), ref.phi));
    }
    std::printf("max relative difference over 12 updates (%ld Darcy sub-steps each, up to %ld sparse spheres): pressure "
                "%.2e, ball force %.2e, wall force %.2e, strain %.2e, solid fraction %.2e\n",
                substeps, sparse, worstP, worstF, worstW, worstE, worstPhi);
    EXPECT_GT(substeps, 1);
    // The constraint's dV/V (6e-5 per update here) is a difference of two volumes computed in two ways (the core's
    // polyhedron, the reference's product of extents): their round-off of 1e-16 is 2e-12 of dV/V, and of the shift.
    EXPECT_LT(worstP, 1e-11);
    EXPECT_LT(worstF, 1e-12);
    EXPECT_LT(worstW, 1e-11);
    EXPECT_LT(worstE, 1e-12);
    EXPECT_LT(worstPhi, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(PressureLawsAndGradings, ReferenceStep,
                         ::testing::Combine(::testing::Values(PressureLawKind::Paper, PressureLawKind::Porosity),
                                            ::testing::Values(SphereRadiusRule::Packing, SphereRadiusRule::Ball),
                                            ::testing::Values(0.0, 0.4)));
