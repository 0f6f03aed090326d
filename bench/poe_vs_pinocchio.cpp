// poe_vs_pinocchio - times poe against Pinocchio, side by side in one process.
// See bench/README.md for the method and bench/RESULTS.md for the numbers.
//
// Every model is loaded from a URDF of example-robot-data by Pinocchio, and
// the identical poe model is built here from Pinocchio's model. Both
// libraries then get the same pool of random states. The Pinocchio side calls
// the precompiled instantiations in the wheel's libpinocchio_default.so
// (Eigen::Ref<const VectorXd> arguments, Eigen::Ref outputs), so the code
// timed is the wheel's, not a header-inlined copy built with our flags.
//
// Modes (all print tab-separated records, see report.py):
//   check                 poe and Pinocchio agree on every state of the pool?
//   time                  check, then median ns per call over interleaved batches
//   count                 instruction counts, meant to run under
//                         valgrind --tool=callgrind --instr-atstart=no
//   profile M A L         K calls of one function (model M, algorithm A,
//                         library L = poe|pin) under callgrind, for
//                         callgrind_annotate
// Options: --robots DIR (example-robot-data's robots/), --batches N,
//          --batch-ms X, --calls K, --pool P (cycle through the first P
//          states only; P = 1 repeats one state), --verbose (time: a
//          readable line per measurement on stderr).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <sched.h>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

extern "C" {
#include "poe/poe.h"
}

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define HAVE_CALLGRIND 1
#else
#define HAVE_CALLGRIND 0
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#define CALLGRIND_ZERO_STATS
#define CALLGRIND_DUMP_STATS_AT(label)
#define RUNNING_ON_VALGRIND 0
#endif

#ifndef ROBOTS_DIR
#define ROBOTS_DIR ""
#endif

namespace {

using VecRef = Eigen::Ref<const Eigen::VectorXd>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatRef = Eigen::Ref<Eigen::MatrixXd>;
using RowMatRef = Eigen::Ref<RowMajor>;  // Data::dtau_dq and dtau_dv are row-major

constexpr int kPool = 1024;            // random states (a power of two: idx & mask)
int g_pool_mask = kPool - 1;           // the timed loops cycle through the first mask + 1
bool g_verbose = false;                // time: a readable line per measurement on stderr
std::string g_algos;                   // time, count: a comma-separated list of algorithms, or all
constexpr double kMaxRelDiff = 1e-8;   // poe and Pinocchio must agree to this
constexpr std::uint64_t kSeed = 20260101;

[[noreturn]] void die(const std::string &msg)
{
    std::fprintf(stderr, "poe_vs_pinocchio: %s\n", msg.c_str());
    std::exit(1);
}

// ---------------------------------------------------------------------------
// Pinocchio model -> poe model
// ---------------------------------------------------------------------------

// poe's unit screw (w, v) of a 1-DOF Pinocchio joint, from its type: (axis, 0)
// for a revolute joint about an axis through the joint-frame origin, (0, axis)
// for a prismatic one. Anything else has no poe equivalent.
void joint_screw(const pinocchio::JointModel &jm, double S[6])
{
    const std::string t = jm.shortname();
    Eigen::Vector3d axis;
    bool prismatic;
    if (t == "JointModelRevoluteUnaligned") {
        axis = boost::get<pinocchio::JointModelRevoluteUnaligned>(jm.toVariant()).axis;
        prismatic = false;
    } else if (t == "JointModelPrismaticUnaligned") {
        axis = boost::get<pinocchio::JointModelPrismaticUnaligned>(jm.toVariant()).axis;
        prismatic = true;
    } else if (t.size() == 12 && t.compare(0, 10, "JointModel") == 0 &&
               (t[10] == 'R' || t[10] == 'P') && t[11] >= 'X' && t[11] <= 'Z') {
        axis = Eigen::Vector3d::Unit(t[11] - 'X');
        prismatic = t[10] == 'P';
    } else {
        die("joint type " + t + " has no poe equivalent");
    }
    for (int k = 0; k < 3; ++k) {
        S[k] = prismatic ? 0.0 : axis[k];
        S[3 + k] = prismatic ? axis[k] : 0.0;
    }
}

// poe's ten inertial parameters from a Pinocchio inertia (mass, centre of
// mass c, rotational inertia Ic about c): m, h = m c, and the rotational
// inertia about the frame origin Io = Ic + m (|c|^2 1 - c c^T), packed
// (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) - tools/make_golden.py does the same.
poe_inertia inertia_params(const pinocchio::Inertia &Y)
{
    const double m = Y.mass();
    const Eigen::Vector3d c = Y.lever();
    const Eigen::Matrix3d Io =
        Y.inertia().matrix() + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    poe_inertia G;
    G.m = m;
    for (int k = 0; k < 3; ++k)
        G.h[k] = m * c[k];
    const int r[6] = {0, 0, 0, 1, 1, 2}, s[6] = {0, 1, 2, 1, 2, 2};
    for (int k = 0; k < 6; ++k)
        G.I[k] = Io(r[k], s[k]);
    return G;
}

// The poe model of a Pinocchio model whose joints are all 1-DOF revolute or
// prismatic: joint i of poe is Pinocchio's joint i + 1 (0 is the universe),
// parent = parents[i] - 1, M_i = jointPlacements[i]. Limits are left infinite
// (they do not enter the dynamics).
void to_poe(const pinocchio::Model &pm, poe_model &m)
{
    const int n = pm.njoints - 1;
    if (pm.nq != n || pm.nv != n)
        die("model " + pm.name + ": not one coordinate per joint");
    if (n < 1 || n > POE_MAX_JOINTS)
        die("model " + pm.name + ": joint count outside 1..POE_MAX_JOINTS");
    std::memset(&m, 0, sizeof m);
    m.n = n;
    for (int i = 0; i < n; ++i) {
        const int j = i + 1;
        if (pm.joints[j].nq() != 1 || pm.joints[j].nv() != 1)
            die("joint " + pm.names[j] + " is not 1-DOF");
        m.parent[i] = static_cast<int>(pm.parents[j]) - 1;
        const pinocchio::SE3 &X = pm.jointPlacements[j];
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                m.M[i].R[r][c] = X.rotation()(r, c);
            m.M[i].p[r] = X.translation()[r];
        }
        joint_screw(pm.joints[j], m.S[i]);
        m.G[i] = inertia_params(pm.inertias[j]);
        m.lower[i] = -INFINITY;
        m.upper[i] = INFINITY;
        m.velocity[i] = INFINITY;
        m.effort[i] = INFINITY;
        m.passive[i] = 0;
    }
    for (int k = 0; k < 3; ++k)
        m.gravity[k] = pm.gravity.linear()[k];
    const poe_status st = poe_model_validate(&m);
    if (st != POE_OK)
        die("model " + pm.name + ": poe_model_validate: " + poe_status_string(st) + " at joint " +
            std::to_string(poe_model_first_invalid_joint(&m)));
}

// ---------------------------------------------------------------------------
// The benchmark models
// ---------------------------------------------------------------------------

struct Bench {
    std::string name;         // short name used in the tables
    std::string description;  // where it comes from
    pinocchio::Model pm;
    std::unique_ptr<pinocchio::Data> pd;
    std::unique_ptr<poe_model> poe = std::make_unique<poe_model>();
    std::unique_ptr<poe_data> pdata = std::make_unique<poe_data>();
    int n = 0, depth = 0;
    // The pool of states, n x kPool, column k = state k (contiguous: poe
    // reads the raw column, Pinocchio a Ref to the same memory).
    Eigen::MatrixXd Q, QD, QDD, TAU;
    // poe outputs
    std::vector<double> tau, qdd, dq, dqd, dqdd, M, Minv;
    // Pinocchio's dqdd/dq and dqdd/dqd: its Data holds them row-major, but
    // the wheel instantiates computeABADerivatives for column-major outputs.
    Eigen::MatrixXd pin_ddq_dq, pin_ddq_dv;

    VecRef q(int k) const { return VecRef(Q.col(k)); }
    VecRef qd(int k) const { return VecRef(QD.col(k)); }
    VecRef qdd_in(int k) const { return VecRef(QDD.col(k)); }
    VecRef tau_in(int k) const { return VecRef(TAU.col(k)); }
};

std::unique_ptr<Bench> make_bench(const std::string &name, const std::string &description,
                                  pinocchio::Model pm)
{
    auto b = std::make_unique<Bench>();
    b->name = name;
    b->description = description;
    b->pm = std::move(pm);
    b->pd = std::make_unique<pinocchio::Data>(b->pm);
    to_poe(b->pm, *b->poe);
    const int n = b->n = b->poe->n;
    std::vector<int> depth(n);
    for (int i = 0; i < n; ++i) {
        depth[i] = b->poe->parent[i] < 0 ? 1 : depth[b->poe->parent[i]] + 1;
        b->depth = std::max(b->depth, depth[i]);
    }
    // Random states: q, qd, qdd uniform in [-1.5, 1.5]; the ABA input tau is
    // the RNEA of the state, so that ABA returns accelerations of order one.
    std::mt19937_64 rng(kSeed + n);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    auto fill = [&](Eigen::MatrixXd &X) {
        X.resize(n, kPool);
        for (int k = 0; k < kPool; ++k)
            for (int i = 0; i < n; ++i)
                X(i, k) = u(rng);
    };
    fill(b->Q);
    fill(b->QD);
    fill(b->QDD);
    b->TAU.resize(n, kPool);
    for (int k = 0; k < kPool; ++k)
        b->TAU.col(k) = pinocchio::rnea(b->pm, *b->pd, b->q(k), b->qd(k), b->qdd_in(k));
    b->tau.assign(n, 0);
    b->qdd.assign(n, 0);
    b->dq.assign(n * n, 0);
    b->dqd.assign(n * n, 0);
    b->dqdd.assign(n * n, 0);
    b->M.assign(n * n, 0);
    b->Minv.assign(n * n, 0);
    b->pin_ddq_dq.setZero(n, n);
    b->pin_ddq_dv.setZero(n, n);
    return b;
}

pinocchio::Model load_urdf(const std::string &path)
{
    pinocchio::Model pm;
    pinocchio::urdf::buildModel(path, pm);  // fixed base
    return pm;
}

std::vector<std::unique_ptr<Bench>> make_models(const std::string &robots)
{
    std::vector<std::unique_ptr<Bench>> v;
    const std::string ur5 = "ur_description/urdf/ur5_robot.urdf";
    v.push_back(make_bench("ur5", "UR5, " + ur5, load_urdf(robots + "/" + ur5)));

    // Panda with its two finger joints locked at 0 (their links fold into
    // link 7): the 7R arm.
    const std::string panda = "panda_description/urdf/panda.urdf";
    pinocchio::Model full = load_urdf(robots + "/" + panda);
    std::vector<pinocchio::JointIndex> lock;
    for (const char *j : {"panda_finger_joint1", "panda_finger_joint2"}) {
        if (!full.existJointName(j))
            die(std::string("panda: no joint ") + j);
        lock.push_back(full.getJointId(j));
    }
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(full.nq);
    v.push_back(make_bench("panda", "Panda, " + panda + ", fingers locked",
                           pinocchio::buildReducedModel(full, lock, q0)));

    // TALOS humanoid (legs, torso, arms, grippers, head), fixed base: a tree.
    const std::string talos = "talos_data/robots/talos_full_v2.urdf";
    v.push_back(make_bench("talos", "TALOS, " + talos + ", fixed base",
                           load_urdf(robots + "/" + talos)));
    return v;
}

// ---------------------------------------------------------------------------
// The timed calls, one per library and algorithm, on state k
// ---------------------------------------------------------------------------

// CRBA and ABA twice: Pinocchio's LOCAL (default) and WORLD conventions, two
// different implementations; poe's call is the same in both.
enum Algo { RNEA, RNEA_DERIV, CRBA, CRBA_WORLD, ABA, ABA_WORLD, ABA_DERIV, ALGO_COUNT };
const char *const kAlgoName[ALGO_COUNT] = {"rnea", "rnea_derivatives", "crba", "crba_world",
                                           "aba", "aba_world", "aba_derivatives"};

// Accumulates poe's status codes so that a failing call is noticed (and the
// calls cannot be dropped as dead code).
int g_poe_status = 0;

inline void poe_call(Bench &b, Algo a, int k)
{
    const double *q = b.Q.col(k).data(), *qd = b.QD.col(k).data();
    switch (a) {
    case RNEA:
        g_poe_status |= poe_rnea(b.poe.get(), b.pdata.get(), q, qd, b.QDD.col(k).data(), b.tau.data());
        break;
    case RNEA_DERIV:
        g_poe_status |= poe_rnea_derivatives(b.poe.get(), b.pdata.get(), q, qd, b.QDD.col(k).data(),
                                             b.dq.data(), b.dqd.data(), b.dqdd.data());
        break;
    case CRBA:
    case CRBA_WORLD:
        g_poe_status |= poe_crba(b.poe.get(), b.pdata.get(), q, b.M.data());
        break;
    case ABA:
    case ABA_WORLD:
        g_poe_status |= poe_aba(b.poe.get(), b.pdata.get(), q, qd, b.TAU.col(k).data(), b.qdd.data());
        break;
    case ABA_DERIV:
        g_poe_status |= poe_aba_derivatives(b.poe.get(), b.pdata.get(), q, qd, b.TAU.col(k).data(),
                                            b.dq.data(), b.dqd.data(), b.Minv.data());
        break;
    default:
        break;
    }
}

// Pinocchio's outputs stay in its Data: tau, (dtau_dq, dtau_dv, M), M, ddq,
// Minv (with ddq_dq and ddq_dv in the Bench).
inline void pin_call(Bench &b, Algo a, int k)
{
    const pinocchio::Model &m = b.pm;
    pinocchio::Data &d = *b.pd;
    switch (a) {
    case RNEA:
        pinocchio::rnea(m, d, b.q(k), b.qd(k), b.qdd_in(k));
        break;
    case RNEA_DERIV:
        pinocchio::computeRNEADerivatives(m, d, b.q(k), b.qd(k), b.qdd_in(k), RowMatRef(d.dtau_dq),
                                          RowMatRef(d.dtau_dv), MatRef(d.M));
        break;
    case CRBA:
        pinocchio::crba(m, d, b.q(k), pinocchio::Convention::LOCAL);
        break;
    case CRBA_WORLD:
        pinocchio::crba(m, d, b.q(k), pinocchio::Convention::WORLD);
        break;
    case ABA:
        pinocchio::aba(m, d, b.q(k), b.qd(k), b.tau_in(k), pinocchio::Convention::LOCAL);
        break;
    case ABA_WORLD:
        pinocchio::aba(m, d, b.q(k), b.qd(k), b.tau_in(k), pinocchio::Convention::WORLD);
        break;
    case ABA_DERIV:
        pinocchio::computeABADerivatives(m, d, b.q(k), b.qd(k), b.tau_in(k), MatRef(b.pin_ddq_dq),
                                         MatRef(b.pin_ddq_dv), RowMatRef(d.Minv));
        break;
    default:
        break;
    }
}

// Runs `calls` calls of one library's function, cycling through the pool
// from *idx. The switch on the algorithm is hoisted out of the loop.
template <bool Poe>
void run_calls(Bench &b, Algo a, long calls, int *idx)
{
    int k = *idx;
    switch (a) {
#define CASE(A)                                         \
    case A:                                             \
        for (long r = 0; r < calls; ++r) {              \
            if (Poe)                                    \
                poe_call(b, A, k);                      \
            else                                        \
                pin_call(b, A, k);                      \
            k = (k + 1) & g_pool_mask;                  \
        }                                               \
        break;
        CASE(RNEA)
        CASE(RNEA_DERIV)
        CASE(CRBA)
        CASE(CRBA_WORLD)
        CASE(ABA)
        CASE(ABA_WORLD)
        CASE(ABA_DERIV)
#undef CASE
    default:
        break;
    }
    *idx = k;
}

// Whether --algos selects algorithm a (time and count; check runs them all).
bool selected(Algo a)
{
    if (g_algos.empty())
        return true;
    const std::string list = "," + g_algos + ",";
    return list.find("," + std::string(kAlgoName[a]) + ",") != std::string::npos;
}

// ---------------------------------------------------------------------------
// check: poe and Pinocchio compute the same thing
// ---------------------------------------------------------------------------

// max |a - b| / max |b| over the entries (upper triangle only if `upper`).
template <class A, class B>
double rel_diff(const A &a, const B &b, bool upper = false)
{
    double num = 0, den = 0;
    for (Eigen::Index i = 0; i < b.rows(); ++i)
        for (Eigen::Index j = upper ? i : 0; j < b.cols(); ++j) {
            num = std::max(num, std::abs(a(i, j) - b(i, j)));
            den = std::max(den, std::abs(b(i, j)));
        }
    return den > 0 ? num / den : num;
}

bool check(Bench &b)
{
    const int n = b.n;
    enum { TAU, DQ, DQD, MD, MC, MCW, QDD, QDDW, ADQ, ADQD, AMINV, NQ };
    const char *const what[NQ] = {"tau",           "dtau_dq",       "dtau_dqd", "dtau_dqdd",
                                  "crba_M",        "crba_world_M",  "aba_qdd",  "aba_world_qdd",
                                  "aba_dqdd_dq",   "aba_dqdd_dqd",  "aba_Minv"};
    double worst[NQ] = {0};
    using RowMap = Eigen::Map<const RowMajor>;
    using VecMap = Eigen::Map<const Eigen::VectorXd>;
    pinocchio::Data &d = *b.pd;
    for (int k = 0; k < kPool; ++k) {
        for (int a = 0; a < ALGO_COUNT; ++a) {
            poe_call(b, Algo(a), k);
            pin_call(b, Algo(a), k);
            switch (a) {
            case RNEA:
                worst[TAU] = std::max(worst[TAU], rel_diff(VecMap(b.tau.data(), n), d.tau));
                break;
            case RNEA_DERIV:
                worst[DQ] = std::max(worst[DQ], rel_diff(RowMap(b.dq.data(), n, n), d.dtau_dq));
                worst[DQD] = std::max(worst[DQD], rel_diff(RowMap(b.dqd.data(), n, n), d.dtau_dv));
                // Pinocchio fills the upper triangle of the mass matrix only
                worst[MD] = std::max(worst[MD], rel_diff(RowMap(b.dqdd.data(), n, n), d.M, true));
                break;
            case CRBA:
            case CRBA_WORLD:
                worst[a == CRBA ? MC : MCW] = std::max(worst[a == CRBA ? MC : MCW],
                                                       rel_diff(RowMap(b.M.data(), n, n), d.M, true));
                break;
            case ABA:
            case ABA_WORLD:
                worst[a == ABA ? QDD : QDDW] = std::max(worst[a == ABA ? QDD : QDDW],
                                                        rel_diff(VecMap(b.qdd.data(), n), d.ddq));
                break;
            case ABA_DERIV:
                worst[ADQ] = std::max(worst[ADQ], rel_diff(RowMap(b.dq.data(), n, n), b.pin_ddq_dq));
                worst[ADQD] = std::max(worst[ADQD], rel_diff(RowMap(b.dqd.data(), n, n), b.pin_ddq_dv));
                worst[AMINV] = std::max(worst[AMINV], rel_diff(RowMap(b.Minv.data(), n, n), d.Minv, true));
                break;
            default:
                break;
            }
        }
    }
    bool ok = g_poe_status == 0;
    if (!ok)
        std::fprintf(stderr, "poe_vs_pinocchio: %s: a poe call failed (status bits %d)\n",
                     b.name.c_str(), g_poe_status);
    for (int q = 0; q < NQ; ++q) {
        std::printf("check\t%s\t%s\t%.3g\n", b.name.c_str(), what[q], worst[q]);
        if (!(worst[q] <= kMaxRelDiff)) {
            std::fprintf(stderr, "poe_vs_pinocchio: %s: %s differs by %.3g (> %.0e) relative\n",
                         b.name.c_str(), what[q], worst[q], kMaxRelDiff);
            ok = false;
        }
    }
    return ok;
}

// ---------------------------------------------------------------------------
// time: interleaved batches, median ns per call
// ---------------------------------------------------------------------------

using Clock = std::chrono::steady_clock;

template <bool Poe>
double batch_ns_per_call(Bench &b, Algo a, long calls, int *idx)
{
    const auto t0 = Clock::now();
    run_calls<Poe>(b, a, calls, idx);
    const auto t1 = Clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / calls;
}

// Calls needed for a batch of about `ms` milliseconds, after a warm-up of
// 20 ms (caches, branch predictors, clock frequency).
template <bool Poe>
long calibrate(Bench &b, Algo a, double ms, int *idx)
{
    const auto t0 = Clock::now();
    while (Clock::now() - t0 < std::chrono::milliseconds(20))
        run_calls<Poe>(b, a, 16, idx);
    long calls = 16;
    for (;;) {
        const double ns = batch_ns_per_call<Poe>(b, a, calls, idx) * calls;
        if (ns > 0.5e6 * ms || calls > (1L << 30))
            return std::max(1L, static_cast<long>(calls * (1e6 * ms / ns)));
        calls *= 2;
    }
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void time_all(std::vector<std::unique_ptr<Bench>> &models, int batches, double batch_ms)
{
    for (auto &bp : models) {
        Bench &b = *bp;
        for (int ai = 0; ai < ALGO_COUNT; ++ai) {
            const Algo a = Algo(ai);
            if (!selected(a))
                continue;
            int ip = 0, iq = 0;  // both libraries cycle through the same pool from state 0
            const long cp = calibrate<true>(b, a, batch_ms, &ip);
            const long cq = calibrate<false>(b, a, batch_ms, &iq);
            std::vector<double> tp, tq;
            // Alternate which library goes first, so that both see the
            // same machine noise and neither always follows the other.
            for (int r = 0; r < batches; ++r) {
                if (r % 2 == 0) {
                    tp.push_back(batch_ns_per_call<true>(b, a, cp, &ip));
                    tq.push_back(batch_ns_per_call<false>(b, a, cq, &iq));
                } else {
                    tq.push_back(batch_ns_per_call<false>(b, a, cq, &iq));
                    tp.push_back(batch_ns_per_call<true>(b, a, cp, &ip));
                }
            }
            // The ratio is the median of the ratios of neighbouring batches,
            // which cancels noise slower than a batch pair.
            std::vector<double> ratio(tp.size());
            for (size_t r = 0; r < tp.size(); ++r)
                ratio[r] = tp[r] / tq[r];
            const double mp = median(tp), mq = median(tq), mr = median(ratio);
            // time model algo poe_ns pin_ns ratio poe_min pin_min poe_calls pin_calls
            std::printf("time\t%s\t%s\t%.1f\t%.1f\t%.3f\t%.1f\t%.1f\t%ld\t%ld\n", b.name.c_str(),
                        kAlgoName[a], mp, mq, mr, *std::min_element(tp.begin(), tp.end()),
                        *std::min_element(tq.begin(), tq.end()), cp, cq);
            if (g_verbose)
                std::fprintf(stderr, "  %-6s %-17s poe %9.1f ns   pinocchio %9.1f ns   ratio %.2f\n",
                             b.name.c_str(), kAlgoName[a], mp, mq, mr);
            std::fflush(stdout);
        }
    }
    if (g_poe_status)
        die("a poe call failed while timing");
}

// ---------------------------------------------------------------------------
// count: instructions per call under callgrind
// ---------------------------------------------------------------------------

// For every model, algorithm and library: a few uncounted warm-up calls (lazy
// symbol binding), then `calls` calls between CALLGRIND_ZERO_STATS and
// CALLGRIND_DUMP_STATS_AT("count <model> <algo> <lib> <calls>"); report.py
// reads the totals of the dumps.
void count_all(std::vector<std::unique_ptr<Bench>> &models, long calls)
{
    if (!HAVE_CALLGRIND)
        die("built without <valgrind/callgrind.h>: cannot count");
    if (!RUNNING_ON_VALGRIND)
        die("count: run under valgrind --tool=callgrind --instr-atstart=no");
    CALLGRIND_START_INSTRUMENTATION;
    for (auto &bp : models) {
        Bench &b = *bp;
        for (int ai = 0; ai < ALGO_COUNT; ++ai) {
            if (!selected(Algo(ai)))
                continue;
            for (int lib = 0; lib < 2; ++lib) {
                int idx = 0;
                char label[128];
                std::snprintf(label, sizeof label, "count %s %s %s %ld", b.name.c_str(),
                              kAlgoName[ai], lib == 0 ? "poe" : "pin", calls);
                if (lib == 0)
                    run_calls<true>(b, Algo(ai), 4, &idx);
                else
                    run_calls<false>(b, Algo(ai), 4, &idx);
                idx = 0;
                CALLGRIND_ZERO_STATS;
                if (lib == 0)
                    run_calls<true>(b, Algo(ai), calls, &idx);
                else
                    run_calls<false>(b, Algo(ai), calls, &idx);
                CALLGRIND_DUMP_STATS_AT(label);
            }
        }
    }
    CALLGRIND_STOP_INSTRUMENTATION;
    if (g_poe_status)
        die("a poe call failed while counting");
}

// profile: `calls` calls of one function, with instrumentation on for those
// only (run with --instr-atstart=no; without valgrind it just runs them).
void profile(std::vector<std::unique_ptr<Bench>> &models, const std::string &model,
             const std::string &algo, const std::string &lib, long calls)
{
    Bench *b = nullptr;
    for (auto &bp : models)
        if (bp->name == model)
            b = bp.get();
    const char *const *it = std::find(kAlgoName, kAlgoName + ALGO_COUNT, algo);
    if (!b || it == kAlgoName + ALGO_COUNT || (lib != "poe" && lib != "pin"))
        die("profile MODEL ALGO poe|pin: unknown model, algorithm or library");
    const Algo a = Algo(it - kAlgoName);
    int idx = 0;
    if (lib == "poe") {
        run_calls<true>(*b, a, 4, &idx);
        CALLGRIND_START_INSTRUMENTATION;
        run_calls<true>(*b, a, calls, &idx);
        CALLGRIND_STOP_INSTRUMENTATION;
    } else {
        run_calls<false>(*b, a, 4, &idx);
        CALLGRIND_START_INSTRUMENTATION;
        run_calls<false>(*b, a, calls, &idx);
        CALLGRIND_STOP_INSTRUMENTATION;
    }
}

int allowed_cpus()
{
    cpu_set_t set;
    CPU_ZERO(&set);
    return sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : -1;
}

void usage()
{
    std::fprintf(stderr,
                 "usage: poe_vs_pinocchio [--robots DIR] [--batches N] [--batch-ms X] [--calls K] [--pool P]\n"
                 "                        [--verbose] [--algos rnea,crba,...]\n"
                 "                        check | time | count | profile MODEL ALGO poe|pin\n");
    std::exit(2);
}

}  // namespace

int main(int argc, char **argv)
{
    std::string robots = ROBOTS_DIR, mode;
    std::vector<std::string> rest;
    int batches = 41;
    double batch_ms = 2.0;
    long calls = 100;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc)
                usage();
            return argv[++i];
        };
        if (s == "--robots")
            robots = value();
        else if (s == "--batches")
            batches = std::max(1, std::atoi(value().c_str()));
        else if (s == "--batch-ms")
            batch_ms = std::max(0.01, std::atof(value().c_str()));
        else if (s == "--verbose")
            g_verbose = true;
        else if (s == "--algos") {
            g_algos = value();
            for (size_t at = 0; at <= g_algos.size();) {
                const size_t end = std::min(g_algos.find(',', at), g_algos.size());
                if (std::find(kAlgoName, kAlgoName + ALGO_COUNT, g_algos.substr(at, end - at)) ==
                    kAlgoName + ALGO_COUNT)
                    die("--algos: unknown algorithm " + g_algos.substr(at, end - at));
                at = end + 1;
            }
        }
        else if (s == "--pool") {
            const int p = std::atoi(value().c_str());
            if (p < 1 || p > kPool || (p & (p - 1)))
                die("--pool: a power of two in 1.." + std::to_string(kPool));
            g_pool_mask = p - 1;
        } else if (s == "--calls")
            calls = std::max(1L, std::atol(value().c_str()));
        else if (mode.empty())
            mode = s;
        else
            rest.push_back(s);
    }
    if (mode.empty())
        usage();
    if (POE_CONFIG_CHECK() != POE_OK)
        die("poe was built with another POE_MAX_JOINTS or poe_real");
    if (robots.empty())
        die("no example-robot-data directory: pass --robots DIR");

    std::vector<std::unique_ptr<Bench>> models;
    try {
        models = make_models(robots);
    } catch (const std::exception &e) {
        die(std::string("loading the models: ") + e.what());
    }
    std::printf("info\tpinocchio\t%d.%d.%d\n", PINOCCHIO_MAJOR_VERSION, PINOCCHIO_MINOR_VERSION,
                PINOCCHIO_PATCH_VERSION);
    std::printf("info\tcpus_allowed\t%d\n", allowed_cpus());
    std::printf("info\tpool\t%d\n", g_pool_mask + 1);
    for (auto &b : models)
        std::printf("model\t%s\t%d\t%d\t%s\n", b->name.c_str(), b->n, b->depth,
                    b->description.c_str());

    if (mode == "check" || mode == "time") {
        bool ok = true;
        for (auto &b : models)
            ok = check(*b) && ok;
        if (!ok)
            die("poe and Pinocchio disagree: not timing different computations");
        if (mode == "time") {
            std::printf("info\tbatches\t%d\n", batches);
            std::printf("info\tbatch_ms\t%g\n", batch_ms);
            time_all(models, batches, batch_ms);
        }
    } else if (mode == "count") {
        count_all(models, calls);
    } else if (mode == "profile" && rest.size() == 3) {
        profile(models, rest[0], rest[1], rest[2], calls);
    } else {
        usage();
    }
    return 0;
}
