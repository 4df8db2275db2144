#include "baleka/sim/plant.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <tuple>
#include <vector>

#include "baleka/sim/paths.hpp"

namespace baleka {

namespace {
constexpr double kFootTipLocalZ = -0.3;  // lower-link tip in each lower link's frame (= -l2)

int id_or_throw(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("model has no object named '") + name + "'");
  return id;
}

// MuJoCo's warnings go here instead of stdout; the plant turns them into errors.
thread_local std::string g_last_warning;
void on_mujoco_warning(const char* msg) {
  g_last_warning = msg ? msg : "";
}

// MuJoCo's fatal errors (its default writes MUJOCO_LOG.TXT into the working directory and
// waits for Enter): one line on stderr and exit 3, the simulation-failed code. MuJoCo may not
// be returned into after an error, and it is C: no exception may cross it.
[[noreturn]] void on_mujoco_error(const char* msg) {
  std::fprintf(stderr, "baleka: MuJoCo error: %s\n", msg ? msg : "(no message)");
  std::fflush(stderr);
  std::_Exit(3);
}

void scale_body(mjModel* m, int body, double factor) {
  m->body_mass[body] *= factor;
  for (int k = 0; k < 3; ++k) m->body_inertia[3 * body + k] *= factor;
}
}  // namespace

std::string default_model_path() {
  return find_data_file("models/baleka.xml");
}

namespace {
std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read model '" + path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Adds a hinge `lashN` right after joint `phiN` in the same body, about the same axis, limited
// to +-play/2: the body (the upper link) then turns by phiN + lashN while the actuator and
// the armature (the rotor) act on phiN alone.
std::string add_backlash(std::string xml, double play) {
  for (const std::string n : {"1", "2"}) {
    const std::string tag = "<joint name=\"phi" + n + "\"";
    const auto at = xml.find(tag);
    if (at == std::string::npos) throw std::runtime_error("model has no joint phi" + n);
    const auto end = xml.find("/>", at);
    const auto ax = xml.find("axis=\"", at);
    if (end == std::string::npos || ax == std::string::npos || ax > end)
      throw std::runtime_error("joint phi" + n + " has no axis");
    const auto ax_end = xml.find('"', ax + 6);
    const std::string axis = xml.substr(ax + 6, ax_end - ax - 6);
    std::ostringstream j;
    j.precision(17);
    j << "\n<joint name=\"lash" << n << "\" type=\"hinge\" axis=\"" << axis << "\" range=\""
      << -0.5 * play << " " << 0.5 * play
      << "\" limited=\"true\" solreflimit=\"0.0001 1\" armature=\"1e-6\"/>";
    xml.insert(end + 2, j.str());
  }
  return xml;
}

// The foot's rubber: a pad body on a vertical slide under the foot, the foot's floor contact
// moved onto it. Its spring and damper are set by the plant (the contact stays stiff).
constexpr double kFootPadMassKg = 0.05;
std::string add_foot_pad(std::string xml) {
  const std::string pair = "geom1=\"floor\" geom2=\"foot\"";
  const auto at = xml.find(pair);
  const auto wb = xml.find("</worldbody>");
  if (at == std::string::npos || wb == std::string::npos)
    throw std::runtime_error("model has no foot_floor pair or no worldbody");
  xml.replace(at, pair.size(), "geom1=\"foot_pad\" geom2=\"foot\"");
  std::ostringstream b;
  b.precision(17);
  b << "<body name=\"foot_pad\"><joint name=\"foot_pad\" type=\"slide\" axis=\"0 0 1\" "
       "range=\"-0.05 0.02\"/><geom name=\"foot_pad\" type=\"box\" size=\"0.3 0.3 0.004\" "
       "pos=\"0 0 -0.004\" rgba=\"0.1 0.1 0.1 1\" mass=\""
    << kFootPadMassKg << "\"/></body>\n";
  xml.insert(xml.find("</worldbody>"), b.str());
  return xml;
}
}  // namespace

namespace {
// Compiled models, one per (file, backlash, foot pad): compiling the XML costs far more than a
// short run's bookkeeping, and a sweep builds a plant per point. A plant copies its template and
// applies its parameters to the copy. The file is read once per process.
struct ModelCache {
  std::mutex mu;
  std::map<std::tuple<std::string, double, bool>, mjModel*> models;
  ~ModelCache() {
    for (auto& m : models) mj_deleteModel(m.second);
  }
};

mjModel* compile(const std::string& path, double backlash, bool foot_pad) {
  char err[1024] = {0};
  mjModel* m = nullptr;
  if (backlash > 0 || foot_pad) {
    std::string xml = read_text(path);
    if (backlash > 0) xml = add_backlash(xml, backlash);
    if (foot_pad) xml = add_foot_pad(xml);
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* name = "baleka_variant.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
      throw std::runtime_error("cannot make the model in memory");
    std::memcpy(vfs->filedata[vfs->nfile - 1], xml.data(), xml.size());
    m = mj_loadXML(name, vfs.get(), err, sizeof(err));
    mj_deleteVFS(vfs.get());
  } else {
    m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  }
  if (!m) throw std::runtime_error("cannot load model '" + path + "': " + err);
  return m;
}

mjModel* copy_of_compiled(const std::string& path, double backlash, bool foot_pad) {
  static ModelCache cache;
  std::lock_guard<std::mutex> lock(cache.mu);
  mjModel*& t = cache.models[{path, backlash, foot_pad}];
  if (!t) t = compile(path, backlash, foot_pad);
  return mj_copyModel(nullptr, t);
}
}  // namespace

Plant::Plant(const PlantParams& p) {
  mju_user_warning = on_mujoco_warning;
  mju_user_error = on_mujoco_error;
  const std::string path = p.model_path.empty() ? default_model_path() : p.model_path;
  if (!(p.foot_stiffness_n_per_m >= 0) || !(p.foot_damping_n_s_per_m >= 0))
    throw std::invalid_argument("the foot's stiffness and damping must not be negative");
  const bool pad = p.foot_stiffness_n_per_m > 0;
  model_.reset(copy_of_compiled(path, p.backlash_rad > 0 ? p.backlash_rad : 0.0, pad));
  m_ = model_.get();
  data_.reset(mj_makeData(m_));
  d_ = data_.get();
  if (!d_) throw std::runtime_error("MuJoCo could not allocate the model's data");

  const int j_slider = id_or_throw(m_, mjOBJ_JOINT, "slider");
  const int j_phi1 = id_or_throw(m_, mjOBJ_JOINT, "phi1");
  const int j_phi2 = id_or_throw(m_, mjOBJ_JOINT, "phi2");
  const int j_knee1 = id_or_throw(m_, mjOBJ_JOINT, "knee1");
  const int j_knee2 = id_or_throw(m_, mjOBJ_JOINT, "knee2");
  q_slider_ = m_->jnt_qposadr[j_slider];
  q_phi1_ = m_->jnt_qposadr[j_phi1];
  q_phi2_ = m_->jnt_qposadr[j_phi2];
  q_knee1_ = m_->jnt_qposadr[j_knee1];
  q_knee2_ = m_->jnt_qposadr[j_knee2];
  v_slider_ = m_->jnt_dofadr[j_slider];
  v_phi1_ = m_->jnt_dofadr[j_phi1];
  v_phi2_ = m_->jnt_dofadr[j_phi2];
  if (p.backlash_rad > 0) {
    q_lash1_ = m_->jnt_qposadr[id_or_throw(m_, mjOBJ_JOINT, "lash1")];
    q_lash2_ = m_->jnt_qposadr[id_or_throw(m_, mjOBJ_JOINT, "lash2")];
  }
  site_hip_ = id_or_throw(m_, mjOBJ_SITE, "hip");
  site_foot_ = id_or_throw(m_, mjOBJ_SITE, "foot");
  site_foot2_ = id_or_throw(m_, mjOBJ_SITE, "foot2");
  geom_floor_ = id_or_throw(m_, mjOBJ_GEOM, "floor");
  geom_foot_ = id_or_throw(m_, mjOBJ_GEOM, "foot");
  if (pad) {
    geom_pad_ = id_or_throw(m_, mjOBJ_GEOM, "foot_pad");
    body_pad_ = id_or_throw(m_, mjOBJ_BODY, "foot_pad");
  }
  body_body_ = id_or_throw(m_, mjOBJ_BODY, "body");
  eq_lock_ = id_or_throw(m_, mjOBJ_EQUALITY, "body_lock");
  const int eq_loop = id_or_throw(m_, mjOBJ_EQUALITY, "footloop");
  const int b_upper1 = id_or_throw(m_, mjOBJ_BODY, "upper1");
  const int b_upper2 = id_or_throw(m_, mjOBJ_BODY, "upper2");
  const int b_lower1 = id_or_throw(m_, mjOBJ_BODY, "lower1");
  body_lower1_ = b_lower1;
  const int b_lower2 = id_or_throw(m_, mjOBJ_BODY, "lower2");

  // Link lengths from the model itself.
  geom_.l1 = -m_->body_pos[3 * b_lower1 + 2];
  geom_.l2 = -kFootTipLocalZ;
  geom_.d = p.motor_spacing_m;

  // Timestep; the stiff constraints follow at 2 x dt (MuJoCo clamps below that anyway).
  if (!(p.timestep_s > 0)) throw std::invalid_argument("timestep must be positive");
  if (!(p.loop_timeconst_steps >= 2))
    throw std::invalid_argument("the loop's time constant must be at least 2 timesteps");
  m_->opt.timestep = p.timestep_s;
  m_->opt.integrator = p.integrator == Integrator::rk4        ? mjINT_RK4
                       : p.integrator == Integrator::implicit ? mjINT_IMPLICIT
                                                              : mjINT_EULER;
  m_->opt.cone = p.cone == FrictionCone::pyramidal ? mjCONE_PYRAMIDAL : mjCONE_ELLIPTIC;
  m_->opt.solver = p.solver == Solver::pgs  ? mjSOL_PGS
                   : p.solver == Solver::cg ? mjSOL_CG
                                            : mjSOL_NEWTON;
  m_->opt.iterations = p.solver_iterations;
  m_->opt.tolerance = p.solver_tolerance;
  const double solref = 2.0 * p.timestep_s;
  const double contact =
      p.contact_timeconst_s > 0 ? std::max(p.contact_timeconst_s, solref) : solref;
  for (int k = 0; k < m_->npair; ++k) m_->pair_solref[mjNREF * k] = contact;  // the contacts
  for (int e = 0; e < m_->neq; ++e)
    m_->eq_solref[mjNREF * e] = p.loop_timeconst_steps * p.timestep_s;
  // Joint limits keep the model's (softer) hard-stop time constant, never below 2 x dt.
  for (int j = 0; j < m_->njnt; ++j)
    m_->jnt_solref[mjNREF * j] = std::max(m_->jnt_solref[mjNREF * j], solref);
  m_->opt.gravity[2] = -p.gravity_m_s2;

  // The reach: knee1's extended stop at the knee angle of the upright leg at that radius.
  if (p.reach_m != 0) {
    const auto q = exact_inverse(geom_, {0.0, -p.reach_m});
    const auto k = knee_angles(geom_, q.value);
    if (!(p.reach_m > 0.3) || !q.ok() || !k.ok()) {
      std::ostringstream os;
      os << "the leg's reach must be 0 (the model's stop) or above 0.3 m and short of the "
            "straight leg's "
         << geom_.l1 + geom_.l2 << " m";
      throw std::invalid_argument(os.str());
    }
    m_->jnt_range[2 * j_knee1] = k.value.knee1;
  }

  // Motor spacing: each upper link hinges at its own motor axis.
  m_->body_pos[3 * b_upper1 + 0] = -0.5 * p.motor_spacing_m;
  m_->body_pos[3 * b_upper2 + 0] = +0.5 * p.motor_spacing_m;

  // Masses.
  if (p.body_mass_kg >= 0) {
    if (!(m_->body_mass[body_body_] > 0)) throw std::runtime_error("model body has no mass");
    scale_body(m_, body_body_, p.body_mass_kg / m_->body_mass[body_body_]);
  }
  if (p.leg_mass_scale != 1.0)
    for (int b : {b_upper1, b_upper2, b_lower1, b_lower2}) scale_body(m_, b, p.leg_mass_scale);

  // Frictions and rotor inertia.
  m_->dof_frictionloss[v_slider_] = p.guide_friction_n;
  guide_friction_n_ = p.guide_friction_n;
  guide_load_friction_ = p.guide_load_friction;
  for (int v = 0; v < m_->nv; ++v) m_->dof_solref[mjNREF * v] = solref;
  for (int v : {v_phi1_, v_phi2_}) {
    m_->dof_frictionloss[v] = p.motor_friction_nm;
    m_->dof_damping[v] = p.motor_damping_nm_s;
    m_->dof_armature[v] = p.armature_kg_m2;
  }
  for (int j : {j_knee1, j_knee2}) {
    m_->dof_frictionloss[m_->jnt_dofadr[j]] = p.knee_friction_nm;
    m_->dof_damping[m_->jnt_dofadr[j]] = p.knee_damping_nm_s;
  }
  if (pad) {
    // The spring's rest length carries the pad's own weight: unloaded, its top is at z = 0.
    const int j = id_or_throw(m_, mjOBJ_JOINT, "foot_pad");
    q_pad_ = m_->jnt_qposadr[j];
    m_->jnt_stiffness[j] = p.foot_stiffness_n_per_m;
    m_->dof_damping[m_->jnt_dofadr[j]] = p.foot_damping_n_s_per_m;
  }

  mj_setConst(m_, d_);
  if (pad) m_->qpos_spring[q_pad_] = kFootPadMassKg * p.gravity_m_s2 / p.foot_stiffness_n_per_m;
  // The connect anchors are the lower-link tips in each link's own frame, whatever d is.
  double* ed = m_->eq_data + mjNEQDATA * eq_loop;
  ed[0] = 0;
  ed[1] = 0;
  ed[2] = kFootTipLocalZ;
  ed[3] = 0;
  ed[4] = 0;
  ed[5] = kFootTipLocalZ;
  mj_resetData(m_, d_);
}

Plant::~Plant() = default;

void Plant::FreeModel::operator()(mjModel* m) const {
  mj_deleteModel(m);
}
void Plant::FreeData::operator()(mjData* d) const {
  mj_deleteData(d);
}

double Plant::foot_pad_deflection_m() const {
  return q_pad_ >= 0 ? -d_->qpos[q_pad_] : 0.0;
}

double Plant::foot_radius_m() const {
  return m_->geom_size[3 * geom_foot_];
}

std::array<double, 2> Plant::stop_radii() const {
  const int j = id_or_throw(m_, mjOBJ_JOINT, "knee1");
  // The knee bends further the more the leg folds: bisect r for each end of its range.
  auto knee_at = [&](double r) {
    const auto q = exact_inverse(geom_, {0.0, -r});
    return q.ok() ? knee_angles(geom_, q.value).value.knee1 : NAN;
  };
  std::array<double, 2> out{};
  for (int end = 0; end < 2; ++end) {
    const double limit = m_->jnt_range[2 * j + (end == 0 ? 1 : 0)];
    double lo = 0.1501, hi = 0.4499;  // inside the singular ends
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (knee_at(mid) > limit ? lo : hi) = mid;
    }
    out[end] = 0.5 * (lo + hi);
  }
  return out;
}

double Plant::hip_height_for_clearance(double clearance_m, double r_m, double theta_rad) const {
  return clearance_m - to_xy({r_m, theta_rad}).y + foot_radius_m();
}

void Plant::reset(const InitialState& init) {
  const double r0 = init.on_stop ? stop_radii()[1] : init.r_m;
  const FootXY foot = to_xy({r0, init.theta_rad});
  const auto q = exact_inverse(geom_, foot);
  if (!q.ok()) {
    std::ostringstream os;
    os << "initial leg state r=" << r0 << " m, theta=" << init.theta_rad << " rad is "
       << to_string(q.status) << " with motor spacing d=" << geom_.d << " m";
    throw std::invalid_argument(os.str());
  }
  const auto knees = knee_angles(geom_, q.value);
  double hip = init.hip_height_m;
  if (std::isnan(hip)) {
    if (std::isnan(init.foot_clearance_m))
      throw std::invalid_argument("initial state needs a hip height or a foot clearance");
    hip = hip_height_for_clearance(init.foot_clearance_m, r0, init.theta_rad);
  }
  mj_resetData(m_, d_);
  d_->qpos[q_slider_] = hip;
  d_->qpos[q_phi1_] = q.value.phi1;
  d_->qpos[q_phi2_] = q.value.phi2;
  d_->qpos[q_knee1_] = knees.value.knee1;
  d_->qpos[q_knee2_] = knees.value.knee2;
  std::memset(d_->qvel, 0, sizeof(mjtNum) * m_->nv);
  std::memset(d_->ctrl, 0, sizeof(mjtNum) * m_->nu);
  set_body_locked(init.body_locked);
  mj_forward(m_, d_);
  for (int i = 0; i < mjNWARNING; ++i) d_->warning[i].number = 0;
  warn_seen_.fill(0);
}

void Plant::set_body_locked(bool locked) {
  m_->eq_active[eq_lock_] = locked ? 1 : 0;
  m_->eq_data[mjNEQDATA * eq_lock_] = d_->qpos[q_slider_] - m_->qpos0[q_slider_];
}

void Plant::set_body_force(double fz_n) {
  std::memset(d_->xfrc_applied + 6 * body_body_, 0, 6 * sizeof(mjtNum));
  d_->xfrc_applied[6 * body_body_ + 2] = fz_n;
}

void Plant::step(const std::array<double, 2>& tau) {
  d_->ctrl[0] = tau[0];
  d_->ctrl[1] = tau[1];
  step_start_s_ = d_->time;
  // The carriage's friction from the floor's push as it stood after the last step.
  if (guide_load_friction_ > 0)
    m_->dof_frictionloss[v_slider_] =
        guide_friction_n_ + guide_load_friction_ * std::max(0.0, foot_floor_force_n());
  mj_step(m_, d_);
  check_warnings();
}

void Plant::check_warnings() {
  static const struct {
    int id;
    const char* what;
  } kChecked[] = {{mjWARN_BADQACC, "bad acceleration (NaN or huge qacc)"},
                  {mjWARN_BADQPOS, "bad number in qpos"},
                  {mjWARN_BADQVEL, "bad number in qvel"},
                  {mjWARN_CONTACTFULL, "contact overflow (nconmax too small)"},
                  {mjWARN_CNSTRFULL, "constraint overflow (njmax too small)"},
                  {mjWARN_BADCTRL, "bad number in ctrl"}};
  for (const auto& w : kChecked) {
    if (d_->warning[w.id].number > 0) {
      std::ostringstream os;
      // MuJoCo has reset the state (and its clock): report the step that failed.
      const double t = step_start_s_ + m_->opt.timestep;
      os << "MuJoCo instability at t = " << t << " s: " << w.what;
      if (!g_last_warning.empty()) os << " (" << g_last_warning << ")";
      g_last_warning.clear();
      throw SimulationError(os.str(), t);
    }
  }
  for (int i = 0; i < m_->nq; ++i)
    if (!std::isfinite(d_->qpos[i])) throw SimulationError("NaN in the state", d_->time);
}

double Plant::time_s() const {
  return d_->time;
}
double Plant::timestep_s() const {
  return m_->opt.timestep;
}

MotorAngles Plant::motor_angles() const {
  return {d_->qpos[q_phi1_], d_->qpos[q_phi2_]};
}

std::array<double, 2> Plant::motor_velocities() const {
  return {d_->qvel[v_phi1_], d_->qvel[v_phi2_]};
}

double Plant::total_mass_kg() const {
  double s = 0;
  for (int b = 1; b < m_->nbody; ++b)
    if (b != body_pad_) s += m_->body_mass[b];  // the pad is the floor's rubber, not the robot's
  return s;
}

void Plant::floor_forces(double& foot_n, double& body_n) const {
  foot_n = body_n = 0;
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    int other;
    double sign;
    if (c.geom1 == geom_floor_ || c.geom1 == geom_pad_) {
      other = c.geom2;
      sign = 1.0;  // the normal points from the floor (or the foot's pad) to the other geom
    } else if (c.geom2 == geom_floor_ || c.geom2 == geom_pad_) {
      other = c.geom1;
      sign = -1.0;
    } else {
      continue;
    }
    mjtNum f[6];
    mj_contactForce(m_, d_, i, f);
    // World force on geom2 = f0 n + f1 t1 + f2 t2 (frame rows n, t1, t2).
    const double fz = f[0] * c.frame[2] + f[1] * c.frame[5] + f[2] * c.frame[8];
    if (other == geom_foot_)
      foot_n += sign * fz;
    else if (m_->geom_bodyid[other] == body_body_)
      body_n += sign * fz;
  }
}

double Plant::foot_floor_force_n() const {
  double foot = 0, body = 0;
  floor_forces(foot, body);
  return foot;
}

GroundTruth Plant::truth() const {
  GroundTruth t;
  const double* hip = d_->site_xpos + 3 * site_hip_;
  const double* foot = d_->site_xpos + 3 * site_foot_;
  const double* foot2 = d_->site_xpos + 3 * site_foot2_;
  t.body_z = hip[2];
  t.body_vz = d_->qvel[v_slider_];
  t.foot_x = foot[0] - hip[0];
  t.foot_z = foot[2] - hip[2];
  t.loop_error_m = std::sqrt((foot[0] - foot2[0]) * (foot[0] - foot2[0]) +
                             (foot[1] - foot2[1]) * (foot[1] - foot2[1]) +
                             (foot[2] - foot2[2]) * (foot[2] - foot2[2]));
  t.foot_penetration_m = std::max(0.0, foot_radius_m() - foot[2]);
  t.foot_world_x = foot[0];
  t.link_angles = {d_->qpos[q_phi1_] + (q_lash1_ >= 0 ? d_->qpos[q_lash1_] : 0.0),
                   d_->qpos[q_phi2_] + (q_lash2_ >= 0 ? d_->qpos[q_lash2_] : 0.0)};
  floor_forces(t.grf_z, t.body_floor_fz);
  return t;
}

double Plant::foot_roll_rad() const {
  const double* R = d_->xmat + 9 * body_lower1_;
  return std::atan2(R[2], R[0]);
}

double Plant::effective_radial_mass_kg() {
  // Reduced inertia on the independent coordinates (phi1, phi2): M_red = S^T M S with
  // S = d q_full / d(phi1, phi2) (the knees follow the closed chain).
  const MotorAngles q = motor_angles();
  const double h = 1e-7;
  std::vector<double> S(static_cast<size_t>(m_->nv) * 2, 0.0);
  S[static_cast<size_t>(v_phi1_) * 2 + 0] = 1.0;
  S[static_cast<size_t>(v_phi2_) * 2 + 1] = 1.0;
  const int v_knee1 = m_->jnt_dofadr[mj_name2id(m_, mjOBJ_JOINT, "knee1")];
  const int v_knee2 = m_->jnt_dofadr[mj_name2id(m_, mjOBJ_JOINT, "knee2")];
  for (int k = 0; k < 2; ++k) {
    MotorAngles qp = q, qm = q;
    (k == 0 ? qp.phi1 : qp.phi2) += h;
    (k == 0 ? qm.phi1 : qm.phi2) -= h;
    const auto kp = knee_angles(geom_, qp), km = knee_angles(geom_, qm);
    S[static_cast<size_t>(v_knee1) * 2 + k] = (kp.value.knee1 - km.value.knee1) / (2 * h);
    S[static_cast<size_t>(v_knee2) * 2 + k] = (kp.value.knee2 - km.value.knee2) / (2 * h);
  }
  mj_forward(m_, d_);
  std::vector<double> M(static_cast<size_t>(m_->nv) * m_->nv);
  mj_fullM(m_, M.data(), d_->qM);
  double Mr[2][2] = {{0, 0}, {0, 0}};
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int i = 0; i < m_->nv; ++i) {
        if (i == v_slider_) continue;  // body held
        for (int j = 0; j < m_->nv; ++j) {
          if (j == v_slider_) continue;
          Mr[a][b] += S[i * 2 + a] * M[static_cast<size_t>(i) * m_->nv + j] * S[j * 2 + b];
        }
      }
  const auto J = jacobian(geom_, q);
  const double det = Mr[0][0] * Mr[1][1] - Mr[0][1] * Mr[1][0];
  const double inv[2][2] = {{Mr[1][1] / det, -Mr[0][1] / det}, {-Mr[1][0] / det, Mr[0][0] / det}};
  const double jr[2] = {J.value(0, 0), J.value(0, 1)};
  double lam = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) lam += jr[a] * inv[a][b] * jr[b];
  return 1.0 / lam;
}

std::vector<std::string> Plant::qpos_names() const {
  std::vector<std::string> names(static_cast<std::size_t>(m_->nq));
  for (int j = 0; j < m_->njnt; ++j) {
    const int adr = m_->jnt_qposadr[j];
    const int n = j + 1 < m_->njnt ? m_->jnt_qposadr[j + 1] - adr : m_->nq - adr;
    const char* name = mj_id2name(m_, mjOBJ_JOINT, j);
    const std::string base = name ? name : "joint" + std::to_string(j);
    for (int k = 0; k < n; ++k)
      names[static_cast<std::size_t>(adr + k)] = n == 1 ? base : base + "_" + std::to_string(k);
  }
  return names;
}

void Plant::copy_qpos(double* out) const {
  for (int i = 0; i < m_->nq; ++i) out[i] = d_->qpos[i];
}

}  // namespace baleka
