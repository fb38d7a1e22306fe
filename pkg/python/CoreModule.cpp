// Boost.Python binding of the core (the way YADE binds its own C++): numpy arrays in and out, C++ errors
// turned into Python exceptions (ValueError for bad input, FloatingPointError for a non-finite result).
#include <boost/python.hpp>
#include <boost/python/numpy.hpp>

#include <cstring>
#include <stdexcept>
#include <string>

#include "../BackgroundStep.hpp"
#include "../FluidCore.hpp"
#include "../RandomPacking.hpp"

#include <omp.h>

namespace bp = boost::python;
namespace np = boost::python::numpy;
using namespace msflow;

namespace {

// The core as Python holds it: with the worker that can run its update in the background. Every binding
// below waits for that update first (ready()), so Python never reads the core while the worker writes it.
struct BoundCore : FluidCore {
    BackgroundStep background{*this};
};

FluidCore& ready(BoundCore& c) {
    if (c.background.pending()) {  // not running(): an update that failed before this call still owes its error
        PyThreadState* saved = PyEval_SaveThread();  // let other Python threads run while the worker finishes
        try {
            c.background.finish();
        } catch (...) {
            PyEval_RestoreThread(saved);
            throw;
        }
        PyEval_RestoreThread(saved);
    }
    return c;
}

// A C-contiguous float64 array of shape (n, cols), or cols == 0 for shape (n,).
const double* checkedData(const np::ndarray& a, long cols, const char* name, long& rows) {
    if (a.get_dtype() != np::dtype::get_builtin<double>()) throw std::invalid_argument(std::string(name) + ": expected a float64 array");
    if (!(a.get_flags() & np::ndarray::C_CONTIGUOUS)) throw std::invalid_argument(std::string(name) + ": expected a C-contiguous array");
    const int nd = a.get_nd();
    if (cols == 0 && nd != 1) throw std::invalid_argument(std::string(name) + ": expected a 1-d array");
    if (cols > 0 && !(nd == 2 && a.shape(1) == cols)) throw std::invalid_argument(std::string(name) + ": expected shape (n, " + std::to_string(cols) + ")");
    rows = long(a.shape(0));
    return reinterpret_cast<const double*>(a.get_data());
}

std::vector<Vec3> toVec3(const np::ndarray& a, const char* name) {
    long rows;
    const double* d = checkedData(a, 3, name, rows);
    std::vector<Vec3> v(rows);
    for (long i = 0; i < rows; ++i) v[i] = Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
    return v;
}

std::vector<double> toScalars(const np::ndarray& a, const char* name) {
    long rows;
    const double* d = checkedData(a, 0, name, rows);
    return std::vector<double>(d, d + rows);
}

np::ndarray fromScalars(const std::vector<double>& v) {
    np::ndarray a = np::empty(bp::make_tuple(v.size()), np::dtype::get_builtin<double>());
    if (!v.empty()) std::memcpy(a.get_data(), v.data(), v.size() * sizeof(double));
    return a;
}

np::ndarray fromVec3(const std::vector<Vec3>& v) {
    np::ndarray a = np::empty(bp::make_tuple(v.size(), 3), np::dtype::get_builtin<double>());
    double* d = reinterpret_cast<double*>(a.get_data());
    for (size_t i = 0; i < v.size(); ++i)
        for (int k = 0; k < 3; ++k) d[3 * i + k] = v[i][k];
    return a;
}

template <class T>
np::ndarray fromIntegers(const std::vector<T>& v) {
    np::ndarray a = np::empty(bp::make_tuple(v.size()), np::dtype::get_builtin<long>());
    long* d = reinterpret_cast<long*>(a.get_data());
    for (size_t i = 0; i < v.size(); ++i) d[i] = long(v[i]);
    return a;
}

// The core's parameters by name, one row each: setParameters (from a dict) and defaultParameters read the
// same table, so a parameter is named here once (py/msflow/core.py's table is held to it by a test).
struct ParameterField {
    const char* name;
    double Parameters::*real = nullptr;
    bool Parameters::*flag = nullptr;
    // a named choice: its name from the parameters, and the parameters' field from a name
    std::string (*choiceName)(const Parameters&) = nullptr;
    void (*setChoice)(Parameters&, const std::string&) = nullptr;
};

const std::vector<ParameterField>& parameterFields() {
    static const std::vector<ParameterField> fields = {
        {"fluidModulus", &Parameters::fluidModulus},
        {"permeability", &Parameters::permeability},
        {"fluidDensity", &Parameters::fluidDensity},
        {"gravity", &Parameters::gravity},
        {"sphereFactor", &Parameters::sphereFactor},
        {"skin", &Parameters::skin},
        {"darcy", nullptr, &Parameters::darcy},
        {"substepping", nullptr, &Parameters::substepping},
        {"networkCorrection", nullptr, &Parameters::networkCorrection},
        {"wallImages", nullptr, &Parameters::wallImages},
        {"drainedGap", nullptr, &Parameters::drainedGap},
        {"cellVolumeConstraint", nullptr, &Parameters::cellVolumeConstraint},
        {"minimumPressure", &Parameters::minimumPressure},
        {"forceModel", nullptr, nullptr, [](const Parameters& p) { return forceModelName(p.forceModel); },
         [](Parameters& p, const std::string& v) { p.forceModel = forceModelFromName(v); }},
        {"pressureLaw", nullptr, nullptr, [](const Parameters& p) { return pressureLawName(p.pressureLaw); },
         [](Parameters& p, const std::string& v) { p.pressureLaw = pressureLawFromName(v); }},
        {"sphereRadius", nullptr, nullptr, [](const Parameters& p) { return sphereRadiusRuleName(p.sphereRadius); },
         [](Parameters& p, const std::string& v) { p.sphereRadius = sphereRadiusRuleFromName(v); }},
        {"darcyScheme", nullptr, nullptr, [](const Parameters& p) { return darcySchemeName(p.darcyScheme); },
         [](Parameters& p, const std::string& v) { p.darcyScheme = darcySchemeFromName(v); }},
    };
    return fields;
}

// Every parameter must be given (py/msflow/core.py passes its whole table), so none is left at a stale value.
void setParameters(BoundCore& c, const bp::dict& values) {
    Parameters p;
    for (const ParameterField& f : parameterFields()) {
        if (!values.has_key(f.name)) throw std::invalid_argument(std::string(f.name) + ": missing");
        const bp::object v = values[f.name];
        if (f.real) {
            bp::extract<double> x(v);
            if (!x.check()) throw std::invalid_argument(std::string(f.name) + ": expected a number");
            p.*f.real = x();
        } else if (f.flag) {
            if (!PyBool_Check(v.ptr())) throw std::invalid_argument(std::string(f.name) + ": expected True or False");
            p.*f.flag = v.ptr() == Py_True;
        } else {
            bp::extract<std::string> x(v);
            if (!x.check()) throw std::invalid_argument(std::string(f.name) + ": expected a string");
            f.setChoice(p, x());
        }
    }
    if (bp::len(values) != long(parameterFields().size()))
        throw std::invalid_argument("setParameters: unknown parameter among " + std::string(bp::extract<std::string>(bp::str(values.keys()))));
    ready(c).setParameters(p);
}

// The C++ defaults, for the test that holds py/msflow/core.py's table to them.
bp::dict defaultParameters() {
    const Parameters p;
    bp::dict d;
    for (const ParameterField& f : parameterFields()) {
        if (f.real) d[f.name] = p.*f.real;
        else if (f.flag) d[f.name] = p.*f.flag;
        else d[f.name] = f.choiceName(p);
    }
    return d;
}

void setBalls(BoundCore& c, const np::ndarray& pos, const np::ndarray& radii) { ready(c).setBalls(toVec3(pos, "positions"), toScalars(radii, "radii")); }

// Planes first, then facets. facetVertices is (F, 9): three absolute vertices per facet; facetPositions
// (F, 3) are the facets' body positions. areas, drained and drainedPressures have one entry per wall.
void setWalls(BoundCore& c, const np::ndarray& planePoints, const np::ndarray& planeNormals, const np::ndarray& facetVertices,
              const np::ndarray& facetPositions, const np::ndarray& areas, const np::ndarray& drained, const np::ndarray& drainedPressures) {
    const auto points = toVec3(planePoints, "planePoints"), normals = toVec3(planeNormals, "planeNormals");
    if (points.size() != normals.size()) throw std::invalid_argument("planeNormals: expected one normal per plane point");
    long nf;
    const double* fv = checkedData(facetVertices, 9, "facetVertices", nf);
    const auto fpos = toVec3(facetPositions, "facetPositions");
    if (long(fpos.size()) != nf) throw std::invalid_argument("facetPositions: expected one position per facet");
    const auto area = toScalars(areas, "areas"), isDrained = toScalars(drained, "drained"), held = toScalars(drainedPressures, "drainedPressures");
    const size_t nw = points.size() + size_t(nf);
    if (area.size() != nw) throw std::invalid_argument("areas: expected one entry per wall");
    if (isDrained.size() != nw) throw std::invalid_argument("drained: expected one entry per wall");
    if (held.size() != nw) throw std::invalid_argument("drainedPressures: expected one entry per wall");
    std::vector<Wall> walls;
    for (size_t i = 0; i < points.size(); ++i) {
        try {
            walls.push_back(makePlane(points[i], normals[i]));
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("planeNormals: plane ") + std::to_string(i) + ": " + e.what());
        }
    }
    for (long f = 0; f < nf; ++f) {
        std::array<Vec3, 3> v;
        for (int k = 0; k < 3; ++k) v[k] = Vec3(fv[9 * f + 3 * k], fv[9 * f + 3 * k + 1], fv[9 * f + 3 * k + 2]);
        try {
            walls.push_back(makeFacet(fpos[f], v));
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("facetVertices: facet ") + std::to_string(f) + ": " + e.what());
        }
    }
    for (size_t w = 0; w < nw; ++w) {
        if (!std::isfinite(area[w]) || area[w] < 0) throw std::invalid_argument("areas: entry " + std::to_string(w) + " must be finite and >= 0 (0: computed)");
        if (!std::isfinite(held[w])) throw std::invalid_argument("drainedPressures: entry " + std::to_string(w) + " is not finite");
        walls[w].givenArea = area[w];
        walls[w].drained = isDrained[w] != 0;
        walls[w].drainedPressure = held[w];
    }
    ready(c).setWalls(walls);
}

// The other cores of a partitioned cell as a Python object reaches them (msflow.partition: mpi4py under
// yade.mpy): refresh(values), sum(values) and max(values), each taking and returning a float64 array. A Python
// error raised there comes back out of the update that called it.
class PythonExchange : public Exchange {
public:
    explicit PythonExchange(bp::object peer) : peer_(std::move(peer)) {}
    void refresh(std::vector<double>& v) override { call("refresh", v); }
    void sum(std::vector<double>& v) override { call("sum", v); }
    void max(std::vector<double>& v) override { call("max", v); }

private:
    void call(const char* name, std::vector<double>& v) {
        const bp::object out = peer_.attr(name)(fromScalars(v));
        const np::ndarray a = np::from_object(out, np::dtype::get_builtin<double>(), 1, 1, np::ndarray::C_CONTIGUOUS);
        const std::vector<double> back = toScalars(a, name);
        if (back.size() != v.size())
            throw std::invalid_argument(std::string("exchange.") + name + ": returned " + std::to_string(back.size()) + " values for " +
                                        std::to_string(v.size()));
        v = back;
    }
    bp::object peer_;
};

void setPartition(BoundCore& c, const np::ndarray& owned, bp::object exchange) {
    const std::vector<double> flags = toScalars(owned, "owned");
    std::vector<unsigned char> mask(flags.size());
    for (size_t i = 0; i < flags.size(); ++i) mask[i] = flags[i] != 0;
    ready(c).setPartition(mask, exchange.is_none() ? nullptr : std::make_shared<PythonExchange>(exchange));
}

void step(BoundCore& c, const np::ndarray& pos, const np::ndarray& wallPos, double dt) {
    ready(c).step(toVec3(pos, "positions"), toVec3(wallPos, "wallPositions"), dt);
}

// step() on `threads` OpenMP threads, then the caller's setting back: in YADE the caller is the simulation
// thread, whose OpenMP setting YADE's own parallel loops share, and YADE is idle while the core runs.
void stepOnThreads(BoundCore& c, const np::ndarray& pos, const np::ndarray& wallPos, double dt, int threads) {
    if (threads < 1) throw std::invalid_argument("threads: must be >= 1, got " + std::to_string(threads));
    const int callers = omp_get_max_threads();
    omp_set_num_threads(threads);
    try {
        step(c, pos, wallPos, dt);
    } catch (...) {
        omp_set_num_threads(callers);
        throw;
    }
    omp_set_num_threads(callers);
}
// The update of step(), started on the core's worker thread (threads: its OpenMP threads); any later call
// waits for it, finishStep() explicitly, and raises what it raised.
void startStep(BoundCore& c, const np::ndarray& pos, const np::ndarray& wallPos, double dt, int threads) {
    // Its exchange calls Python, which the worker thread must not.
    if (ready(c).partitioned()) throw std::logic_error("startStep: a core holding part of a cell updates in the caller's thread (step)");
    c.background.start(toVec3(pos, "positions"), toVec3(wallPos, "wallPositions"), dt, threads);
}
void finishStep(BoundCore& c) { ready(c); }
bool stepRunning(BoundCore& c) { return c.background.running(); }

void setPressures(BoundCore& c, const np::ndarray& p) { ready(c).setPressures(toScalars(p, "pressures")); }
void setVolumetricStrains(BoundCore& c, const np::ndarray& e) { ready(c).setVolumetricStrains(toScalars(e, "volumetricStrains")); }
void setReference(BoundCore& c, const np::ndarray& pos, const np::ndarray& wallPos) {
    ready(c).setReference(toVec3(pos, "positions"), toVec3(wallPos, "wallPositions"));
}

np::ndarray pressures(BoundCore& c) { return fromScalars(ready(c).pressures()); }
np::ndarray ballForces(BoundCore& c) { return fromVec3(ready(c).ballForces()); }
np::ndarray wallForces(BoundCore& c) { return fromVec3(ready(c).wallForces()); }
np::ndarray fluidStiffnessProduct(BoundCore& c, const np::ndarray& v) {
    return fromVec3(ready(c).fluidStiffnessProduct(toVec3(v, "displacements")));
}
np::ndarray wallFluidStiffness(BoundCore& c) {
    const FluidCore& core = ready(c);
    const std::vector<double> k = core.wallFluidStiffness();
    const long nw = core.wallCount();
    np::ndarray a = np::empty(bp::make_tuple(nw, nw), np::dtype::get_builtin<double>());
    std::copy(k.begin(), k.end(), reinterpret_cast<double*>(a.get_data()));
    return a;
}
np::ndarray volumetricIncrements(BoundCore& c) { return fromScalars(ready(c).volumetricIncrements()); }
np::ndarray volumetricStrains(BoundCore& c) { return fromScalars(ready(c).volumetricStrains()); }
np::ndarray solidFractions(BoundCore& c) { return fromScalars(ready(c).solidFractions()); }
np::ndarray sphereRadii(BoundCore& c) { return fromScalars(ready(c).sphereRadii()); }
np::ndarray wettedAreas(BoundCore& c) { return fromScalars(ready(c).wettedAreas()); }
bp::tuple relativeMotionOf(BoundCore& c) {
    const RelativeMotion m = ready(c).relativeMotion();
    return bp::make_tuple(fromVec3(m.displacement), fromScalars(m.reach));
}
np::ndarray degenerate(BoundCore& c) { return fromIntegers(ready(c).degenerate()); }
np::ndarray sparse(BoundCore& c) { return fromIntegers(ready(c).sparse()); }
double cellVolume(BoundCore& c) { return ready(c).cellVolume(); }
np::ndarray vapour(BoundCore& c) { return fromScalars(ready(c).vapour()); }
void setVapour(BoundCore& c, const np::ndarray& v) { ready(c).setVapour(toScalars(v, "vapour")); }
void setCellVolume(BoundCore& c, double volume) { ready(c).setCellVolume(volume); }
np::ndarray referencePositions(BoundCore& c) { return fromVec3(ready(c).referencePositions()); }
np::ndarray referenceWallPositions(BoundCore& c) { return fromVec3(ready(c).referenceWallPositions()); }

bp::tuple cellGeometry(BoundCore& c, const np::ndarray& wallPos, const np::ndarray& point) {
    const auto x0 = toVec3(point.reshape(bp::make_tuple(1, 3)), "interiorPoint");
    const CellGeometry g = ready(c).cellGeometry(toVec3(wallPos, "wallPositions"), x0[0]);
    return bp::make_tuple(fromScalars(g.area), fromVec3(g.inward), g.volume);
}

bp::tuple links(BoundCore& c) {
    const SphereLinks& L = ready(c).links();
    return bp::make_tuple(fromIntegers(L.start), fromIntegers(L.other), fromScalars(L.distance), fromIntegers(L.link), fromIntegers(L.member),
                          fromIntegers(L.wallStart), fromIntegers(L.wall));
}

bp::dict diagnostics(BoundCore& c) {
    const Diagnostics& d = ready(c).diagnostics();
    bp::dict out;
    out["updates"] = d.updates;
    out["membershipRebuilds"] = d.membershipRebuilds;
    out["membershipLocalRebuilds"] = d.membershipLocalRebuilds;
    out["refoundBalls"] = d.refoundBalls;
    out["skin"] = d.skin;
    out["substeps"] = d.substeps;
    out["darcyIterations"] = d.darcyIterations;
    out["degenerateSpheres"] = d.degenerateSpheres;
    out["sparseSpheres"] = d.sparseSpheres;
    out["cavitatedSpheres"] = d.cavitatedSpheres;
    out["stableStep"] = d.stableStep;
    out["networkCorrection"] = d.networkCorrection;
    out["lastDt"] = d.lastDt;
    out["darcyStep"] = d.darcyStep;
    out["meanFieldCorrection"] = d.meanFieldCorrection;
    out["disorderRatio"] = d.disorderRatio;
    out["meanLinks"] = d.meanLinks;
    out["meanMembers"] = d.meanMembers;
    out["meanWallMembers"] = d.meanWallMembers;
    out["timeMembership"] = d.timeMembership;
    out["timeStrainFit"] = d.timeStrainFit;
    out["timePressure"] = d.timePressure;
    out["timeDarcy"] = d.timeDarcy;
    out["timeForces"] = d.timeForces;
    out["totalTimeMembership"] = d.totalMembership;
    out["totalTimeStrainFit"] = d.totalStrainFit;
    out["totalTimePressure"] = d.totalPressure;
    out["totalTimeDarcy"] = d.totalDarcy;
    out["totalTimeForces"] = d.totalForces;
    return out;
}

bp::tuple relaxedPackingPy(long n, const np::ndarray& lo, const np::ndarray& hi, double radius, double spread, unsigned long seed,
                           int iterations) {
    const auto l = toVec3(lo.reshape(bp::make_tuple(1, 3)), "lo"), h = toVec3(hi.reshape(bp::make_tuple(1, 3)), "hi");
    const Packing p = relaxedPacking(n, l[0], h[0], radius, spread, seed, iterations);
    return bp::make_tuple(fromVec3(p.positions), fromScalars(p.radii), p.maxOverlap);
}

void setThreads(int n) {
    if (n < 1) throw std::invalid_argument("threads: must be >= 1, got " + std::to_string(n));
    omp_set_num_threads(n);
}
int threads() { return omp_get_max_threads(); }

// -- Crossing into YADE (its Python API only: YADE 2023.02a ships no C++ headers) --------------------------

// (n, 3) positions from the three per-axis lists of yade._utils.coordsAndDisplacements: reading the floats
// here costs a few ns each, where numpy's conversion of a list costs about 20.
np::ndarray stackAxes(const bp::object& x, const bp::object& y, const bp::object& z) {
    const bp::list axes[3] = {bp::list(x), bp::list(y), bp::list(z)};  // YADE gives lists
    const Py_ssize_t n = PyList_GET_SIZE(axes[0].ptr());
    if (PyList_GET_SIZE(axes[1].ptr()) != n || PyList_GET_SIZE(axes[2].ptr()) != n)
        throw std::invalid_argument("stackAxes: the three axes differ in length");
    np::ndarray a = np::empty(bp::make_tuple(n, 3), np::dtype::get_builtin<double>());
    double* d = reinterpret_cast<double*>(a.get_data());
    for (int k = 0; k < 3; ++k)
        for (Py_ssize_t i = 0; i < n; ++i) {
            d[3 * i + k] = PyFloat_AsDouble(PyList_GET_ITEM(axes[k].ptr(), i));
            if (d[3 * i + k] == -1.0 && PyErr_Occurred()) bp::throw_error_already_set();
        }
    return a;
}

// Writes row i of forces into vectors[i], YADE's own Vector3 objects (minieigen's Eigen::Vector3d, reached
// through the converter YADE registered with Boost.Python): setPermF takes a Vector3 as it is, where a
// tuple or list goes through a sequence converter at about 0.15 us a call.
void fillVector3s(const bp::list& vectors, const np::ndarray& forces) {
    long rows;
    const double* f = checkedData(forces, 3, "forces", rows);
    if (bp::len(vectors) != rows) throw std::invalid_argument("forces: expected one row per vector");
    for (long i = 0; i < rows; ++i) {
        bp::extract<Vec3&> v(vectors[i]);
        if (!v.check()) throw std::invalid_argument("vectors: expected YADE Vector3 objects");
        v() = Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    }
}

void translateInvalid(const std::invalid_argument& e) { PyErr_SetString(PyExc_ValueError, e.what()); }
void translateRuntime(const std::runtime_error& e) { PyErr_SetString(PyExc_RuntimeError, e.what()); }
void translateNumerical(const NumericalFailure& e) { PyErr_SetString(PyExc_FloatingPointError, e.what()); }

}  // namespace

BOOST_PYTHON_MODULE(_core) {
    np::initialize();
    bp::register_exception_translator<std::invalid_argument>(&translateInvalid);
    bp::register_exception_translator<std::runtime_error>(&translateRuntime);
    bp::register_exception_translator<NumericalFailure>(&translateNumerical);
    bp::def("relaxedPacking", &relaxedPackingPy,
            "relaxedPacking(n, lo, hi, radius, spread, seed, iterations) -> (positions, radii, maxOverlap): a random packing made "
            "without a DEM run (balls pushed apart until their overlaps are small), for tests and benchmarks.");
    bp::def("stackAxes", &stackAxes, "stackAxes(x, y, z) -> (n, 3) array from three sequences of floats.");
    bp::def("fillVector3s", &fillVector3s, "fillVector3s(vectors, forces): writes row i of forces into the YADE Vector3 vectors[i].");
    bp::def("setThreads", &setThreads, "setThreads(n): OpenMP threads used by the core.");
    bp::def("threads", &threads, "threads() -> OpenMP threads used by the core.");
    bp::def("defaultParameters", &defaultParameters, "defaultParameters() -> dict of the C++ core's parameter defaults.");
    bp::class_<BoundCore, boost::noncopyable>("CoreImpl", "Low-level msflow core; use msflow.FluidCore.", bp::init<>())
        .def("setParameters", &setParameters)
        .def("setBalls", &setBalls)
        .def("setWalls", &setWalls)
        .def("setPartition", &setPartition,
             "setPartition(owned, exchange): the core holds part of a cell (pkg/Partition.hpp): owned (float64, one per "
             "ball, nonzero: owned; the others are its halo) and exchange, an object with refresh, sum and max.")
        .def("partitioned", +[](BoundCore& c) { return ready(c).partitioned(); })
        .def("step", &step)
        .def("stepOnThreads", &stepOnThreads)
        .def("startStep", &startStep)
        .def("finishStep", &finishStep)
        .def("stepRunning", &stepRunning)
        .def("exchange", +[](BoundCore& c, double dt) { ready(c).exchange(dt); })
        .def("pressures", &pressures)
        .def("setPressures", &setPressures)
        .def("ballForces", &ballForces)
        .def("wallForces", &wallForces)
        .def("fluidStiffnessProduct", &fluidStiffnessProduct)
        .def("wallFluidStiffness", &wallFluidStiffness)
        .def("volumetricIncrements", &volumetricIncrements)
        .def("volumetricStrains", &volumetricStrains)
        .def("setVolumetricStrains", &setVolumetricStrains)
        .def("solidFractions", &solidFractions)
        .def("sphereRadii", &sphereRadii)
        .def("wettedAreas", &wettedAreas)
        .def("relativeMotion", &relativeMotionOf)
        .def("degenerate", &degenerate)
        .def("sparse", &sparse)
        .def("referencePositions", &referencePositions)
        .def("referenceWallPositions", &referenceWallPositions)
        .def("setReference", &setReference)
        .def("links", &links)
        .def("cellGeometry", &cellGeometry)
        .def("cellVolume", &cellVolume)
        .def("vapour", &vapour)
        .def("setVapour", &setVapour)
        .def("setCellVolume", &setCellVolume)
        .def("diagnostics", &diagnostics)
        .def("criticalStep", +[](BoundCore& c) { return ready(c).criticalStep(); })
        .def("disorderRatio", +[](BoundCore& c) { return ready(c).disorderRatio(); })
        .def("setDisorderRatio", +[](BoundCore& c, double r) { ready(c).setDisorderRatio(r); })
        .def("recalibrate", +[](BoundCore& c) { ready(c).recalibrate(); })
        .def("setSpatialOrder", +[](BoundCore& c, bool on) { ready(c).setSpatialOrder(on); },
             "setSpatialOrder(on): whether the next setBalls lays the balls out in space (the default) or keeps the "
             "caller's order. No result depends on it; the speed of large specimens does (benchmark_core.py --layout).")
        .def("fluidContent", +[](BoundCore& c) { return ready(c).fluidContent(); })
        .def("ballCount", +[](BoundCore& c) { return ready(c).ballCount(); })
        .def("wallCount", +[](BoundCore& c) { return ready(c).wallCount(); });
}
