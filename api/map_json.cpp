#include "api/map_json.hpp"

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::api {

using engine::InputError;
using nlohmann::json;

namespace {

// ---- writing -------------------------------------------------------------------------------

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json network_json(const engine::TanhNetwork& n) {
  json w1 = json::array();
  for (Eigen::Index k = 0; k < n.w1.rows(); ++k) w1.push_back(vec(n.w1.row(k).transpose()));
  return {{"inputs", n.inputs()},
          {"hidden", n.hidden()},
          {"input_center", vec(n.input_center)},
          {"input_scale", vec(n.input_scale)},
          {"output_center", n.output_center},
          {"output_scale", n.output_scale},
          {"w1", w1},
          {"b1", vec(n.b1)},
          {"w2", vec(n.w2)},
          {"b2", n.b2}};
}

json correction_json(const engine::BatteryCorrection& c) {
  return {{"enabled", c.enabled},
          {"kappa_s_per_j", c.kappa_s_per_j},
          {"zeta", c.enabled ? network_json(c.zeta) : json(nullptr)}};
}

json lm_json(const engine::LmOptions& o) {
  return {{"max_epochs", o.max_epochs},
          {"patience", o.patience},
          {"min_epochs", o.min_epochs},
          {"restarts", o.restarts},
          {"screen_epochs", o.screen_epochs},
          {"mu_initial", o.mu_initial},
          {"mu_decrease", o.mu_decrease},
          {"mu_increase", o.mu_increase},
          {"mu_max", o.mu_max},
          {"weight_decay", o.weight_decay},
          {"min_gradient", o.min_gradient},
          {"min_improvement", o.min_improvement},
          {"min_validation_gain", o.min_validation_gain},
          {"seed", o.seed}};
}

}  // namespace

json fit_options_to_json(const engine::MapFitOptions& o) {
  const auto& n = o.nominal;
  const auto& b = o.battery;
  return {
      {"seed", o.seed},
      {"validation_fraction", o.validation_fraction},
      {"nominal",
       {{"hidden", n.hidden},
        {"hinge_weight", n.hinge_weight},
        {"min_branch_points", n.min_branch_points},
        {"min_points_per_weight", n.min_points_per_weight},
        {"branches",
         {{"min_line_points", n.branches.min_line_points},
          {"neighbours", n.branches.neighbours},
          {"far_rising_cap_s", n.branches.far_rising_cap_s}}},
        {"convexity",
         {{"weight", n.convexity.weight},
          {"min_curvature_s_per_j2", n.convexity.min_curvature_s_per_j2},
          {"battery_points", n.convexity.battery_points},
          {"max_values", n.convexity.max_values}}},
        {"gradient", {{"weight", n.gradient.weight}, {"rising_branch", n.gradient.rising_branch}}},
        {"lm", lm_json(n.lm)}}},
      {"battery",
       {{"affected_min_s", b.affected_min_s},
        {"affected_rmse_factor", b.affected_rmse_factor},
        {"affected_rmse_local", b.affected_rmse_local},
        {"affected_weight", b.affected_weight},
        {"underestimate_factor", b.underestimate_factor},
        {"unaffected_weight", b.unaffected_weight},
        {"min_affected_points", b.min_affected_points},
        {"max_slices", b.max_slices},
        {"zeta_hidden", b.zeta_hidden},
        {"zeta_lm", lm_json(b.zeta_lm)},
        {"zeta_form", engine::battery_zeta_form_name(b.zeta_form)},
        {"network_hidden", b.network_hidden}}}};
}

namespace {

json range_json(const engine::InputRange& r) {
  return {{"min", r.min}, {"max", r.max}};
}

// ---- reading -------------------------------------------------------------------------------

// A JSON object read field by field; finish() rejects the fields nobody asked for.
class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw InputError(path_, "must be a JSON object");
  }

  const json& at(const std::string& key) {
    used_.insert(key);
    const auto it = j_.find(key);
    if (it == j_.end()) throw InputError(field(key), "is missing");
    return *it;
  }
  std::string field(const std::string& key) const { return path_ + "." + key; }

  double number(const std::string& key) { return as_number(at(key), field(key)); }
  std::uint64_t uint(const std::string& key) {
    const json& v = at(key);
    if (!v.is_number_unsigned()) throw InputError(field(key), "must be a non-negative integer");
    return v.get<std::uint64_t>();
  }
  int integer(const std::string& key) {
    const json& v = at(key);
    if (!v.is_number_integer()) throw InputError(field(key), "must be an integer");
    const auto x = v.get<std::int64_t>();
    if (x < INT32_MIN || x > INT32_MAX) throw InputError(field(key), "is out of range");
    return static_cast<int>(x);
  }
  std::size_t count(const std::string& key) { return static_cast<std::size_t>(uint(key)); }
  bool boolean(const std::string& key) {
    const json& v = at(key);
    if (!v.is_boolean()) throw InputError(field(key), "must be true or false");
    return v.get<bool>();
  }
  std::string text(const std::string& key) {
    const json& v = at(key);
    if (!v.is_string()) throw InputError(field(key), "must be a string");
    return v.get<std::string>();
  }
  Reader object(const std::string& key) { return Reader(at(key), field(key)); }
  bool has(const std::string& key) const { return j_.contains(key); }

  void finish() const {
    for (const auto& [key, value] : j_.items())
      if (used_.count(key) == 0) throw InputError(field(key), "is not a known field");
  }

  static double as_number(const json& v, const std::string& where) {
    if (!v.is_number()) throw InputError(where, "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) throw InputError(where, "must be finite");
    return x;
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

Eigen::VectorXd read_vec(Reader& r, const std::string& key, Eigen::Index size) {
  const json& a = r.at(key);
  const std::string where = r.field(key);
  if (!a.is_array()) throw InputError(where, "must be an array of numbers");
  if (static_cast<Eigen::Index>(a.size()) != size)
    throw InputError(where, "has " + std::to_string(a.size()) + " entries", std::to_string(size));
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i)
    v(i) = Reader::as_number(a[static_cast<std::size_t>(i)], where + "[" + std::to_string(i) + "]");
  return v;
}

engine::TanhNetwork read_network(Reader r) {
  const int n = r.integer("inputs");
  const int h = r.integer("hidden");
  if (n < 1 || n > 16) throw InputError(r.field("inputs"), "is out of range", "1..16");
  if (h < 1 || h > 1000) throw InputError(r.field("hidden"), "is out of range", "1..1000");
  engine::TanhNetwork net = engine::make_tanh_network(n, h);
  net.input_center = read_vec(r, "input_center", n);
  net.input_scale = read_vec(r, "input_scale", n);
  net.output_center = r.number("output_center");
  net.output_scale = r.number("output_scale");
  const json& w1 = r.at("w1");
  if (!w1.is_array() || static_cast<int>(w1.size()) != h)
    throw InputError(r.field("w1"), "must be an array of one row per hidden neuron",
                     std::to_string(h) + " rows");
  for (int k = 0; k < h; ++k) {
    const json& row = w1[static_cast<std::size_t>(k)];
    const std::string where = r.field("w1") + "[" + std::to_string(k) + "]";
    if (!row.is_array() || static_cast<int>(row.size()) != n)
      throw InputError(where, "must be an array of one weight per input", std::to_string(n));
    for (int i = 0; i < n; ++i)
      net.w1(k, i) = Reader::as_number(row[static_cast<std::size_t>(i)],
                                       where + "[" + std::to_string(i) + "]");
  }
  net.b1 = read_vec(r, "b1", h);
  net.w2 = read_vec(r, "w2", h);
  net.b2 = r.number("b2");
  r.finish();
  const std::string where = r.field("").substr(0, r.field("").size() - 1);
  engine::validate_network(net, where.c_str());
  return net;
}

engine::BatteryCorrection read_correction(Reader r) {
  engine::BatteryCorrection c;
  c.enabled = r.boolean("enabled");
  c.kappa_s_per_j = r.number("kappa_s_per_j");
  const json& z = r.at("zeta");
  if (c.enabled) {
    c.zeta = read_network(Reader(z, r.field("zeta")));
    if (c.zeta.inputs() != engine::kZetaPaperInputs &&
        c.zeta.inputs() != engine::kZetaNetworkInputs)
      throw InputError(r.field("zeta.inputs"),
                       "must be 1 (ΔE_b, eq. 61) or 3 (ΔE_f, ΔE_b, E_b,init)", "1 or 3");
  } else if (!z.is_null()) {
    throw InputError(r.field("zeta"), "must be null for a disabled correction");
  }
  r.finish();
  return c;
}

engine::LmOptions read_lm(Reader r) {
  engine::LmOptions o;
  o.max_epochs = r.integer("max_epochs");
  o.patience = r.integer("patience");
  o.min_epochs = r.integer("min_epochs");
  o.restarts = r.integer("restarts");
  o.screen_epochs = r.integer("screen_epochs");
  o.mu_initial = r.number("mu_initial");
  o.mu_decrease = r.number("mu_decrease");
  o.mu_increase = r.number("mu_increase");
  o.mu_max = r.number("mu_max");
  o.weight_decay = r.number("weight_decay");
  o.min_gradient = r.number("min_gradient");
  o.min_improvement = r.number("min_improvement");
  o.min_validation_gain = r.number("min_validation_gain");
  o.seed = r.uint("seed");
  r.finish();
  return o;
}

engine::MapFitOptions read_options(Reader r) {
  engine::MapFitOptions o;
  o.seed = r.uint("seed");
  o.validation_fraction = r.number("validation_fraction");
  {
    Reader n = r.object("nominal");
    o.nominal.hidden = n.integer("hidden");
    o.nominal.hinge_weight = n.number("hinge_weight");
    o.nominal.min_branch_points = n.integer("min_branch_points");
    o.nominal.min_points_per_weight = n.number("min_points_per_weight");
    Reader br = n.object("branches");
    o.nominal.branches.min_line_points = br.integer("min_line_points");
    o.nominal.branches.neighbours = br.integer("neighbours");
    // A map without "far_rising_cap_s" was fitted on every rising point: cap 0 (none).
    o.nominal.branches.far_rising_cap_s =
        br.has("far_rising_cap_s") ? br.number("far_rising_cap_s") : 0.0;
    br.finish();
    // A map without "convexity" was fitted without the penalty, and says so when read back.
    o.nominal.convexity.weight = 0.0;
    if (n.has("convexity")) {
      Reader cv = n.object("convexity");
      o.nominal.convexity.weight = cv.number("weight");
      o.nominal.convexity.min_curvature_s_per_j2 = cv.number("min_curvature_s_per_j2");
      o.nominal.convexity.battery_points = cv.integer("battery_points");
      o.nominal.convexity.max_values = cv.integer("max_values");
      cv.finish();
    }
    // A map without "gradient" was fitted on lap times only.
    o.nominal.gradient.weight = 0.0;
    if (n.has("gradient")) {
      Reader gr = n.object("gradient");
      o.nominal.gradient.weight = gr.number("weight");
      o.nominal.gradient.rising_branch = gr.boolean("rising_branch");
      gr.finish();
    }
    o.nominal.lm = read_lm(n.object("lm"));
    n.finish();
  }
  {
    Reader b = r.object("battery");
    o.battery.affected_min_s = b.number("affected_min_s");
    o.battery.affected_rmse_factor = b.number("affected_rmse_factor");
    // A map without "affected_rmse_local" took the RMSE over the whole map.
    o.battery.affected_rmse_local =
        b.has("affected_rmse_local") && b.boolean("affected_rmse_local");
    o.battery.affected_weight = b.number("affected_weight");
    o.battery.underestimate_factor = b.number("underestimate_factor");
    o.battery.unaffected_weight = b.number("unaffected_weight");
    o.battery.min_affected_points = b.integer("min_affected_points");
    o.battery.max_slices = b.integer("max_slices");
    o.battery.zeta_hidden = b.integer("zeta_hidden");
    o.battery.zeta_lm = read_lm(b.object("zeta_lm"));
    // A map without "zeta_form" was fitted with the paper's form only.
    o.battery.zeta_form = engine::BatteryZetaForm::kPaper;
    if (b.has("zeta_form")) {
      const std::string form = b.text("zeta_form");
      if (form == "paper") {
        o.battery.zeta_form = engine::BatteryZetaForm::kPaper;
      } else if (form == "network") {
        o.battery.zeta_form = engine::BatteryZetaForm::kNetwork;
      } else if (form == "auto") {
        o.battery.zeta_form = engine::BatteryZetaForm::kAuto;
      } else {
        throw InputError(b.field("zeta_form"), "is '" + form + "'", "paper | network | auto");
      }
      o.battery.network_hidden = b.integer("network_hidden");
    }
    b.finish();
  }
  r.finish();
  return o;
}

engine::InputRange read_range(Reader r) {
  engine::InputRange out{r.number("min"), r.number("max")};
  r.finish();
  if (out.min > out.max) throw InputError(r.field("min"), "must not exceed max", "<= max");
  return out;
}

}  // namespace

json map_to_json(const engine::LapTimeMap& map, const json& provenance) {
  if (!provenance.is_object()) throw InputError("provenance", "must be a JSON object");
  const engine::MapMetrics& m = map.metrics;
  const engine::MapPointCounts& c = map.counts;
  json inputs = json::array();
  for (const char* name : engine::kMapInputNames) inputs.push_back(name);
  return {
      {"format", kMapFormat},
      {"format_version", kMapFormatVersion},
      {"inputs", inputs},
      {"ranges",
       {{"fuel_j", range_json(map.ranges.fuel_j)},
        {"battery_delta_j", range_json(map.ranges.battery_delta_j)},
        {"mass_kg", range_json(map.ranges.mass_kg)},
        {"battery_init_j", range_json(map.ranges.battery_init_j)}}},
      {"nominal", {{"n1", network_json(map.n1)}, {"n2", network_json(map.n2)}}},
      {"battery", {{"lower", correction_json(map.lower)}, {"upper", correction_json(map.upper)}}},
      {"metrics",
       {{"rmse_nominal_s", m.rmse_nominal_s},
        {"max_abs_nominal_s", m.max_abs_nominal_s},
        {"rmse_battery_s", m.rmse_battery_s},
        {"max_abs_battery_s", m.max_abs_battery_s},
        {"rmse_full_s", m.rmse_full_s},
        {"max_abs_full_s", m.max_abs_full_s},
        {"train_rmse_nominal_s", m.train_rmse_nominal_s},
        {"mean_lap_time_s", m.mean_lap_time_s},
        {"battery_conservative_fraction", m.battery_conservative_fraction},
        {"affected_threshold_s", m.affected_threshold_s},
        {"far_rising_min_margin_s", m.far_rising_min_margin_s}}},
      {"points",
       {{"nominal_total", c.nominal_total},
        {"nominal_train", c.nominal_train},
        {"nominal_validation", c.nominal_validation},
        {"nominal_falling", c.nominal_falling},
        {"nominal_rising", c.nominal_rising},
        {"nominal_lines", c.nominal_lines},
        {"nominal_far_rising", c.nominal_far_rising},
        {"battery_total", c.battery_total},
        {"battery_train", c.battery_train},
        {"battery_validation", c.battery_validation},
        {"battery_affected_lower", c.battery_affected_lower},
        {"battery_affected_upper", c.battery_affected_upper},
        {"excluded", c.excluded}}},
      {"fit", fit_options_to_json(map.fit_options)},
      {"provenance", provenance},
  };
}

MapDocument map_from_json(const json& doc, const std::string& source) {
  Reader top(doc, source);
  const json& format = top.at("format");
  if (!format.is_string() || format.get<std::string>() != kMapFormat)
    throw InputError(top.field("format"), "is not a lap-time map", kMapFormat);
  if (top.integer("format_version") != kMapFormatVersion)
    throw InputError(top.field("format_version"), "is not supported",
                     std::to_string(kMapFormatVersion));
  json inputs = json::array();
  for (const char* name : engine::kMapInputNames) inputs.push_back(name);
  if (top.at("inputs") != inputs)
    throw InputError(top.field("inputs"), "must list the map's inputs in order", inputs.dump());
  MapDocument out;
  engine::LapTimeMap& map = out.map;
  {
    Reader r = top.object("ranges");
    map.ranges.fuel_j = read_range(r.object("fuel_j"));
    map.ranges.battery_delta_j = read_range(r.object("battery_delta_j"));
    map.ranges.mass_kg = read_range(r.object("mass_kg"));
    map.ranges.battery_init_j = read_range(r.object("battery_init_j"));
    r.finish();
  }
  {
    Reader r = top.object("nominal");
    map.n1 = read_network(r.object("n1"));
    map.n2 = read_network(r.object("n2"));
    if (map.n1.inputs() != 3 || map.n2.inputs() != 3)
      throw InputError(r.field("n1.inputs"), "nominal networks take 3 inputs", "3");
    r.finish();
  }
  {
    Reader r = top.object("battery");
    map.lower = read_correction(r.object("lower"));
    map.upper = read_correction(r.object("upper"));
    r.finish();
  }
  {
    Reader r = top.object("metrics");
    engine::MapMetrics& m = map.metrics;
    m.rmse_nominal_s = r.number("rmse_nominal_s");
    m.max_abs_nominal_s = r.number("max_abs_nominal_s");
    m.rmse_battery_s = r.number("rmse_battery_s");
    m.max_abs_battery_s = r.number("max_abs_battery_s");
    m.rmse_full_s = r.number("rmse_full_s");
    m.max_abs_full_s = r.number("max_abs_full_s");
    m.train_rmse_nominal_s = r.number("train_rmse_nominal_s");
    m.mean_lap_time_s = r.number("mean_lap_time_s");
    m.battery_conservative_fraction = r.number("battery_conservative_fraction");
    m.affected_threshold_s = r.number("affected_threshold_s");
    m.far_rising_min_margin_s =
        r.has("far_rising_min_margin_s") ? r.number("far_rising_min_margin_s") : 0.0;
    r.finish();
  }
  {
    Reader r = top.object("points");
    engine::MapPointCounts& c = map.counts;
    c.nominal_total = r.count("nominal_total");
    c.nominal_train = r.count("nominal_train");
    c.nominal_validation = r.count("nominal_validation");
    c.nominal_falling = r.count("nominal_falling");
    c.nominal_rising = r.count("nominal_rising");
    c.nominal_lines = r.count("nominal_lines");
    c.nominal_far_rising = r.has("nominal_far_rising") ? r.count("nominal_far_rising") : 0;
    c.battery_total = r.count("battery_total");
    c.battery_train = r.count("battery_train");
    c.battery_validation = r.count("battery_validation");
    c.battery_affected_lower = r.count("battery_affected_lower");
    c.battery_affected_upper = r.count("battery_affected_upper");
    c.excluded = r.count("excluded");
    r.finish();
  }
  map.fit_options = read_options(top.object("fit"));
  const json& prov = top.at("provenance");
  if (!prov.is_object()) throw InputError(top.field("provenance"), "must be a JSON object");
  out.provenance = prov;
  top.finish();
  return out;
}

}  // namespace pitwall::api
