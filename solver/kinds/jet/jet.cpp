#include "solver/kinds/jet/jet.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "solver/core/splitmix.hpp"
#include "solver/kinds/column.hpp"
#include "solver/kinds/jet/cross_section_mean.hpp"
#include "solver/kinds/jet/ring_layout.hpp"
#include "solver/kinds/series_analysis.hpp"
#include "solver/statistics/sample_statistics.hpp"

namespace jetsph {

std::vector<KeySpec> Jet::schema() {
  return {{"jet.nozzle_diameter", Type::Real, Value{3e-3}, positive(), "inner diameter d [m] (paper: 3 mm)"},
          {"jet.nozzle_length", Type::Real, Value{4e-3}, positive(), "length of the nozzle [m] (paper: 4 mm)"},
          {"jet.mean_velocity", Type::Real, std::nullopt, positive(), "U in ubar(t) = U + A sin(2 pi t / T) [m/s]"},
          {"jet.pulsation_amplitude", Type::Real, Value{0.0}, non_negative(), "A [m/s]; 0: a steady jet"},
          {"jet.pulsation_period", Type::Real, Value{0.05}, positive(), "T [s] (paper: 0.05 s)"},
          {"jet.inflow_noise", Type::Real, Value{0.0}, in_range(0.0, 0.1),
           "eps, the r.m.s. of a random modulation of U, ubar = U (1 + eps xi(t)) + ...: 32 modes of random phase "
           "below Rayleigh's cut-off U / (2 pi R), drawn from particles.perturbation_seed (each seed another "
           "realisation of the nozzle's noise); 0: none"},
          {"jet.inflow_profile", Type::String, Value{std::string("poiseuille")}, one_of({"poiseuille", "uniform"}),
           "the driven liquid's velocity across the nozzle: poiseuille 2 ubar (1 - r^2/R^2) (the paper) or uniform "
           "ubar (plug inflow)"},
          {"jet.inflow_sampling", Type::String, Value{std::string("centre")}, one_of({"centre", "cell"}),
           "how each column of the nozzle samples the profile: centre (its value at the column's centre, the paper's "
           "lattice) or cell (its mean over the cross-section the column stands for, so that each column carries its "
           "own flux: cross_section_mean.hpp)"},
          {"jet.inflow_layout", Type::String, Value{std::string("lattice")}, one_of({"lattice", "rings"}),
           "the nozzle's cross-section, its liquid and its wall: lattice (the square lattice clipped to the circle, "
           "the paper's) or rings (concentric rings about one particle diameter apart: axisymmetric, ring_layout.hpp)"},
          {"jet.inflow_phases", Type::String, Value{std::string("aligned")}, one_of({"aligned", "random"}),
           "where each column of the nozzle's liquid has its particles along the axis: aligned (in layers across the "
           "nozzle, the paper's lattice) or random (each column shifted by a random fraction of its spacing, drawn "
           "from particles.perturbation_seed: no layer spans the cross-section, and the columns enter one at a time)"},
          {"jet.release_depth", Type::Real, Value{0.0}, non_negative(),
           "the driven liquid becomes free this far above the exit, inside the nozzle [m]; 0: at the exit plane"},
          {"jet.domain_length", Type::Real, Value{0.1}, positive(),
           "liquid farther than this below the exit is removed [m]"},
          {"jet.drop_removal_distance", Type::Real, Value{6e-3}, positive(),
           "a detached piece is removed once it is this far below the attached column's end [m] (keep it above "
           "the distance a drop falls in two observe intervals, so that every piece is counted first)"},
          {"jet.min_drop_diameter", Type::Real, Value{0.0}, non_negative(),
           "smallest detached drop that counts as a pinch-off [m]; 0: half the nozzle diameter"}};
}

void Jet::build(const Scene& scene, State& s) {
  const double d0 = s.d0;
  const long across = particles_across(scene, "jet.nozzle_diameter", d0, 4);
  const long nz = particles_across(scene, "jet.nozzle_length", d0, wall_layers(s));
  R_ = 0.5 * scene.real("jet.nozzle_diameter");
  length_ = static_cast<double>(nz) * d0;
  domain_ = scene.real("jet.domain_length");
  drop_removal_ = scene.real("jet.drop_removal_distance");
  nu_ = scene.real("fluid.kinematic_viscosity");
  gamma_ = scene.real("fluid.surface_tension");
  rho_ = scene.real("fluid.density");
  pulsation_.mean = scene.real("jet.mean_velocity");
  pulsation_.amplitude = scene.real("jet.pulsation_amplitude");
  pulsation_.period = scene.real("jet.pulsation_period");
  pulsation_.noise = InflowNoise(scene.real("jet.inflow_noise"), pulsation_.mean / (2 * std::numbers::pi * R_),
                                 static_cast<std::uint64_t>(scene.integer("particles.perturbation_seed")));
  if (pulsation_.amplitude + pulsation_.mean * pulsation_.noise.bound() >= pulsation_.mean && pulsation_.noise.bound() > 0)
    scene.fail("jet.inflow_noise", fmt::format("with jet.pulsation_amplitude = {} m/s must keep ubar above 0: eps sqrt({}) "
                                               "U + A < U (at most {:.3g})", pulsation_.amplitude, 2 * InflowNoise::kModes,
                                               (1 - pulsation_.amplitude / pulsation_.mean) / std::sqrt(2.0 * InflowNoise::kModes)));
  if (pulsation_.amplitude >= pulsation_.mean)
    scene.fail("jet.pulsation_amplitude", fmt::format("must be below jet.mean_velocity = {} m/s: the nozzle only "
                                                      "injects, it cannot draw the liquid back", pulsation_.mean));
  if (domain_ < 4 * d0) scene.fail("jet.domain_length", "must be at least 4 particle diameters");
  inflow_profile_ = scene.string("jet.inflow_profile") == "uniform" ? InflowProfile::uniform : InflowProfile::poiseuille;
  cell_sampling_ = scene.string("jet.inflow_sampling") == "cell";
  release_z_ = scene.real("jet.release_depth");
  if (release_z_ > length_ - 2 * d0)
    scene.fail("jet.release_depth", fmt::format("must leave at least two particle layers of driven liquid in the "
                                                "{:.4g} m long nozzle (at most {:.4g} m)", length_, length_ - 2 * d0));
  (void)across;
  const double drop = scene.real("jet.min_drop_diameter") > 0 ? scene.real("jet.min_drop_diameter") : R_;
  observer_ = PinchOffObserver(std::numbers::pi / 6 * drop * drop * drop);
  inlet_z_ = cell_centre(nz - 1, d0);
  const bool rings = scene.string("jet.inflow_layout") == "rings";
  const RingLayout disc = rings ? disc_rings(R_, d0) : RingLayout{};
  columns_ = rings ? disc.points : lattice_columns(d0);
  phases_.clear();
  if (scene.string("jet.inflow_phases") == "random") {
    SplitMix random(static_cast<std::uint64_t>(scene.integer("particles.perturbation_seed")) ^ kPhaseStream);
    for (std::size_t c = 0; c < columns_.size(); ++c) phases_.push_back(0.5 * random.uniform());
  }
  if (rings) build_rings(s, nz, disc);
  else build_lattice(s, nz);
}

std::vector<Eigen::Vector2d> Jet::lattice_columns(double d0) const {
  const long reach = static_cast<long>(std::ceil(R_ / d0)) + 1;
  std::vector<Eigen::Vector2d> columns;
  for (long j = -reach; j < reach; ++j)
    for (long i = -reach; i < reach; ++i) {
      const Eigen::Vector2d c(cell_centre(i, d0), cell_centre(j, d0));
      if (c.norm() < R_) columns.push_back(c);
    }
  return columns;
}

namespace {
// The nozzle's wall is a pipe: impermeable along the radius only (state.hpp), also at its lip, where the
// jet slides past the wall's end.
Eigen::Matrix3d pipe_normal_projector(const Eigen::Vector2d& w) {
  const Vec3 n = Vec3(w.x(), w.y(), 0).normalized();
  return n * n.transpose();
}
}  // namespace

// Rings (ring_layout.hpp): each column filled from the inlet layer down to the exit at its spacing
// dz_c = d0^3 / A_c, the wall's rings in layers d0 apart.
void Jet::build_rings(State& s, long nz, const RingLayout& disc) {
  const double d0 = s.d0;
  areas_ = disc.areas;
  shapes_.clear();
  if (cell_sampling_)
    for (const auto& band : disc.bands) shapes_.push_back(annulus_mean(profile(), band.x(), band.y()));
  NozzleInflow shape(R_, d0, pulsation_, inlet_z_, domain_, drop_removal_, columns_, inflow_profile_, release_z_,
                     areas_, shapes_, phases_);
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    const double u = shape.column_speed(c, 0.0);
    for (double z = shape.top(c); z > 0; z -= shape.spacing(c)) {
      s.fluid.add(Vec3(columns_[c].x(), columns_[c].y(), z), Vec3(0, 0, -u), s.next_id++);
      s.fluid.driven.back() = 1;
    }
  }
  const auto wall = annulus_rings(R_, d0, wall_layers(s));
  for (long k = 0; k < nz; ++k)
    for (const auto& w : wall) s.walls.add(Vec3(w.x(), w.y(), cell_centre(k, d0)), pipe_normal_projector(w));
}

// The lattice: its columns (lattice_columns) layer by layer, then the wall (R <= r < R + layers d0).
void Jet::build_lattice(State& s, long nz) {
  const double d0 = s.d0;
  const long layers = wall_layers(s);
  const long reach = static_cast<long>(std::ceil(R_ / d0)) + layers + 1;
  const double wall_outer = R_ + static_cast<double>(layers) * d0;
  areas_.clear();
  shapes_.clear();
  if (cell_sampling_)
    for (const auto& c : columns_) shapes_.push_back(cell_mean(profile(), c, d0, R_));
  NozzleInflow shape(R_, d0, pulsation_, inlet_z_, domain_, drop_removal_, columns_, inflow_profile_, release_z_,
                     {}, shapes_, phases_);
  for (long k = 0; k < nz; ++k) {
    const double z = cell_centre(k, d0);
    for (std::size_t c = 0; c < columns_.size(); ++c) {  // the column's top is inlet_z - phi_c d0
      const Vec3 x(columns_[c].x(), columns_[c].y(), z - (inlet_z_ - shape.top(c)));
      s.fluid.add(x, Vec3(0, 0, -shape.column_speed(c, 0.0)), s.next_id++);
      s.fluid.driven.back() = 1;
    }
    for (long j = -reach; j < reach; ++j)
      for (long i = -reach; i < reach; ++i) {
        const Eigen::Vector2d c(cell_centre(i, d0), cell_centre(j, d0));
        if (c.norm() >= R_ && c.norm() < wall_outer) s.walls.add(Vec3(c.x(), c.y(), z), pipe_normal_projector(c));
      }
  }
}

std::vector<std::unique_ptr<Effect>> Jet::own_effects(const Scene&, const State& s) {
  std::vector<std::unique_ptr<Effect>> out;
  out.push_back(std::make_unique<NozzleInflow>(R_, s.d0, pulsation_, inlet_z_, domain_, drop_removal_, columns_,
                                               inflow_profile_, release_z_, areas_, shapes_, phases_));
  return out;
}

double Jet::velocity_scale(const Scene& scene) const {
  // Free fall from the exit to the end of the domain, on top of the Poiseuille peak speed (the noise's
  // largest excursion included).
  const double U = scene.real("jet.mean_velocity");
  const double u = 2 * (U * (1 + pulsation_.noise.bound()) + scene.real("jet.pulsation_amplitude"));
  const double g = scene.has_effect("gravity") ? scene.vec3("effects.gravity.acceleration").norm() : 0.0;
  return std::sqrt(u * u + 2 * g * scene.real("jet.domain_length"));
}

// The developed jet: the nozzle's liquid and the liquid in free flight down to the expected breakup
// length plus the drop-removal distance (capped at the domain), L = C d (sqrt We + 3 We/Re) with
// C = 5, what the coarse jets give (Weber 1931's form; experiments 12-18): the volume flux times the
// time a free fall from the exit at ubar takes to that depth, which is also the time it takes to
// fill (measured mean particle counts: 3,312 against 2,727 expected at d0 = 0.4 mm, ubar = 0.38
// m/s, 0.25 s; 5,619 against 5,400 for the pulsating jet at 0.3 mm, 0.1 s). The fastest particle: a
// drop falling from the exit to that depth, or the Poiseuille peak; the largest gradient: the
// Poiseuille wall shear 4 u / R.
Kind::Expectation Jet::expectation(const Scene& scene, const State& initial) const {
  constexpr double kBreakupConstant = 5.0;
  const double d = 2 * R_, U = pulsation_.mean, u_peak = pulsation_.mean + pulsation_.amplitude;
  const double g = scene.has_effect("gravity") ? scene.vec3("effects.gravity.acceleration").norm() : 0.0;
  const double We = gamma_ > 0 ? rho_ * U * U * d / gamma_ : 0.0, Re = U * d / nu_;
  const double breakup = We > 0 ? kBreakupConstant * d * (std::sqrt(We) + 3 * We / Re) : domain_;
  const double depth = std::min(domain_, breakup + drop_removal_);
  const double fill = g > 0 ? (std::sqrt(U * U + 2 * g * depth) - U) / g : depth / U;  // time to fall there
  const double end = scene.real("scene.end_time");
  const double column = U * std::numbers::pi * R_ * R_ * fill / (initial.d0 * initial.d0 * initial.d0);
  // Mean over the run of a column that grows linearly over the filling time, then stays.
  const double filled = end > fill ? 1 - 0.5 * fill / end : 0.5 * end / fill;
  Expectation e;
  e.particles_mean = static_cast<double>(initial.fluid.size()) + column * filled;
  e.speed = std::max(2 * u_peak, std::sqrt(U * U + 2 * g * depth));
  e.velocity_gradient = 4 * u_peak / R_;
  return e;
}

std::vector<double> Jet::observe(const State& s, const EffectList& effects, const Neighbours& nb) {
  const Clusters sets = find_clusters(s, nb, kClusterLink * s.d0);
  const double H = observer_.observe(s, sets);
  // The profile after the start-up: from the first pinch-off, for a pulsating jet not before two periods.
  if (!observer_.events().empty() && (pulsation_.amplitude == 0.0 || s.t >= 2 * pulsation_.period))
    profile_.observe(s, sets, attached_label(s, sets));
  t_.push_back(s.t);
  H_.push_back(H);
  double emitted = 0, removed = 0;  // the particle count must change only by these
  for (const auto& e : effects)
    if (const auto* inflow = dynamic_cast<const NozzleInflow*>(e.get())) {
      emitted = static_cast<double>(inflow->emitted());
      removed = static_cast<double>(inflow->removed());
    }
  return {H, static_cast<double>(observer_.attached_particles()), static_cast<double>(observer_.events().size()),
          pulsation_.at(s.t), emitted, removed};
}

void Jet::metrics(const State& s, const EffectList& effects, nlohmann::json& out, std::vector<std::string>& log) const {
  const double d = 2 * R_, U = pulsation_.mean;
  const double Re = U * d / nu_;
  const double We = gamma_ > 0 ? rho_ * U * U * d / gamma_ : 0.0;
  const double Oh = gamma_ > 0 ? nu_ * rho_ / std::sqrt(rho_ * gamma_ * d) : 0.0;
  out["reynolds"] = Re;
  out["weber"] = We;
  out["ohnesorge"] = Oh;
  out["grant_middleman_length"] = We > 0 ? d * 19.5 * std::pow(std::sqrt(We) * (1 + 3 * Oh), 0.85) : 0.0;
  const auto& events = observer_.events();
  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : events) list.push_back({e.t, e.length, e.volume});
  out["pinch_off_events"] = list;
  // Statistics after the first pinch-off (the start-up head), sample_statistics.hpp.
  std::vector<double> lengths;
  for (std::size_t k = 1; k < events.size(); ++k) lengths.push_back(events[k].length);
  const SampleSummary st = summarise(lengths);
  const std::size_t counted = st.n;
  const double L = st.mean;
  out["pinch_off_count"] = counted;
  out["pinch_off_length_mean"] = L;
  out["pinch_off_length_std"] = st.std;
  out["pinch_off_length_sem"] = st.sem;
  if (st.has_interval) {
    out["pinch_off_length_ci95_low"] = st.ci95_low;
    out["pinch_off_length_ci95_high"] = st.ci95_high;
  }
  if (st.has_autocorrelation) out["pinch_off_length_lag1_autocorrelation"] = st.lag1_autocorrelation;
  if (st.batches >= 2) {
    out["pinch_off_length_batches"] = st.batches;
    out["pinch_off_length_batch_ci95_low"] = st.batch_ci95_low;
    out["pinch_off_length_batch_ci95_high"] = st.batch_ci95_high;
  }
  const double weber_scale = We > 0 ? d * (std::sqrt(We) + 3 * We / Re) : 0.0;
  out["breakup_constant"] = counted && weber_scale > 0 ? L / weber_scale : 0.0;
  // Column length after the start-up: from the first pinch-off (the start-up head; the whole run
  // if there was none), and for a pulsating jet not before two forcing periods. Its column takes
  // about the time its liquid needs to pass through it to settle (H / ubar = 77 ms at 0.39 m/s and
  // H = 30 mm, 1.5 periods): measured on a coarse 0.5 s run (A = 0.1 m/s), the periodogram peaks
  // at 2.3 Hz from the first pinch-off (0.03 s; the growth of the mean column length dominates it)
  // and at 20.8 / 21.2 Hz from 0.1 / 0.15 s.
  double t_from = events.empty() ? 0.0 : events.front().t;
  if (pulsation_.amplitude != 0.0) t_from = std::max(t_from, 2 * pulsation_.period);
  std::vector<double> t, H;
  for (std::size_t k = 0; k < t_.size(); ++k)
    if (t_[k] >= t_from) {
      t.push_back(t_[k]);
      H.push_back(H_[k]);
    }
  double Hsum = 0, Hmin = H.empty() ? 0.0 : H.front(), Hmax = Hmin;
  for (double h : H) {
    Hsum += h;
    Hmin = std::min(Hmin, h);
    Hmax = std::max(Hmax, h);
  }
  out["column_length_mean"] = H.empty() ? 0.0 : Hsum / static_cast<double>(H.size());
  out["column_length_peak_to_peak"] = Hmax - Hmin;
  out["column_length_frequency"] = dominant_frequency(t, H);
  // The periodogram cannot tell frequencies apart closer than one cycle per record.
  out["column_length_frequency_resolution"] = t.size() > 1 ? 1 / (t.back() - t.front()) : 0.0;
  // A column that reaches the end of the domain is cut there (nozzle_inflow.hpp): its H(t) and any
  // later pinch-off are then the domain's, not the jet's. Flagged over the analysed window, within
  // two particle diameters of the plane.
  const bool reached = Hmax >= domain_ - 2 * s.d0;  // Hmax = 0 for an empty window
  out["column_reached_domain_end"] = reached;
  if (reached)
    log.push_back(fmt::format("warning: the attached column reached the end of the domain (H = {:.4g} m against "
                              "jet.domain_length = {:.4g} m) and was cut there; H(t) and the pinch-off lengths "
                              "are not the jet's: increase jet.domain_length",
                              Hmax, domain_));
  for (const auto& e : effects)
    if (const auto* inflow = dynamic_cast<const NozzleInflow*>(e.get())) {
      out["injected_volume"] = inflow->injected_volume(s);
      out["injected_volume_expected"] = pulsation_.integral(0.0, s.t) * std::numbers::pi * R_ * R_;
      out["removed_volume"] = inflow->removed_volume(s);
      out["inflow_flux_scale"] = inflow->flux_scale();
    }
  out["wall_particles"] = s.walls.size();
  out["satellite_count"] = observer_.satellites();
  // Rayleigh's fastest rate (x = 0.697) at the nozzle radius.
  const double omega = gamma_ > 0 ? Column::rayleigh_growth_rate(0.697, gamma_, rho_, R_) : 0.0;
  profile_.metrics(s.d0, R_, omega / U, out);
  if (out.contains("column_growth_rate_spatial"))
    log.push_back(fmt::format("jet: the column after the start-up ({} observations): axis deviation {:.3g} m r.m.s.; "
                              "varicose disturbance grows at {:.4g} 1/m along the jet (Rayleigh's omega / ubar "
                              "{:.4g} 1/m) from {:.3g} m at the exit ({:.3g} R)",
                              profile_.observations(), out["axis_deviation_rms"].get<double>(),
                              out["column_growth_rate_spatial"].get<double>(), omega / U,
                              out["disturbance_at_exit"].get<double>(), out["disturbance_at_exit_relative"].get<double>()));
  if (out.contains("column_momentum_speed_change_relative"))
    log.push_back(fmt::format("jet: the column's momentum speed (momentum flux over mass flux) at the last fitted "
                              "station is {:+.3g} % off the inflow's {:.4g} m/s (without gravity the momentum "
                              "theorem keeps it, less the surface tension's pull)",
                              100 * out["column_momentum_speed_change_relative"].get<double>(),
                              out["inflow_momentum_speed"].get<double>()));
  log.push_back(fmt::format("jet: Re = {:.0f}, We = {:.3g}, Oh = {:.3g}; {} pinch-offs ({} after the first, the "
                            "start-up head): L = {:.4g} m, std {:.3g} m, 95 % interval of the mean {}, "
                            "C = L / (d (sqrt We + 3 We/Re)) = {:.3g}; Grant & Middleman L = {:.4g} m; H(t) from "
                            "t = {:.4g} s: mean {:.4g} m, peak-to-peak {:.3g} m, dominant frequency {:.4g} Hz "
                            "(resolution {:.2g} Hz)",
                            Re, We, Oh, events.size(), counted, L, st.std,
                            st.has_interval ? fmt::format("[{:.4g}, {:.4g}] m", st.ci95_low, st.ci95_high)
                                            : std::string("(needs two events)"),
                            out["breakup_constant"].get<double>(), out["grant_middleman_length"].get<double>(), t_from,
                            out["column_length_mean"].get<double>(), Hmax - Hmin,
                            out["column_length_frequency"].get<double>(),
                            out["column_length_frequency_resolution"].get<double>()));
}

void Jet::save(Archive& ar, const std::string& p) const {
  ar.put_reals(p + "t", t_);
  ar.put_reals(p + "column_length", H_);
  observer_.save(ar, p + "pinch_off/");
  profile_.save(ar, p + "profile/");
}

void Jet::load(const Archive& ar, const std::string& p) {
  t_ = ar.reals(p + "t");
  H_ = ar.reals(p + "column_length");
  observer_.load(ar, p + "pinch_off/");
  profile_.load(ar, p + "profile/");
}

double Jet::speed_bound(const Scene& scene) const {
  // sqrt(u_max^2 + 2 g z) at the end of the domain, plus the recoil of a pinched ligament.
  return velocity_scale(scene) + capillary_margin(scene);
}

}  // namespace jetsph
