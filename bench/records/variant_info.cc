#include "bench/records/variant_info.h"

namespace modalbench {

std::optional<bool> VariantInfo::accuracy_controlled() const {
  if (!accuracy) return std::nullopt;
  return *accuracy > 0.0;
}

Json to_json(const VariantInfo& v) {
  Json options = Json::array();
  for (const OptionRange& o : v.options) {
    options.push_back({{"name", o.name}, {"min", o.min}, {"max", o.max}, {"whole", o.whole}});
  }
  Json j = {{"engine", v.engine},
            {"variant", v.variant},
            {"engine_version", text_or_null(v.engine_version)},
            {"precision", text_or_null(v.precision)},
            {"scheme", text_or_null(v.scheme)},
            {"damping", text_or_null(v.damping)},
            {"nominal_order", optional_json(v.nominal_order)},
            {"accuracy", optional_json(v.accuracy)},
            {"unconverged_solver", optional_json(v.unconverged_solver)},
            {"options", options},
            {"description", text_or_null(v.description)}};
  if (!v.family.empty()) j["family"] = v.family;
  return j;
}

VariantInfo read_variant_info(const JsonField& j) {
  VariantInfo v;
  v.engine = j["engine"].string();
  v.variant = j["variant"].string();
  v.family = j.string_or_empty("family");
  v.engine_version = j.string_or_empty("engine_version");
  v.precision = j.string_or_empty("precision");
  if (!v.precision.empty() && v.precision != "double" && v.precision != "float") {
    j["precision"].fail("\"double\" or \"float\"");
  }
  v.scheme = j.string_or_empty("scheme");
  v.damping = j.string_or_empty("damping");
  if (j.has("nominal_order")) v.nominal_order = static_cast<int>(j["nominal_order"].integer(1, 20));
  if (j.has("accuracy")) {
    v.accuracy = j["accuracy"].number();
    if (!(*v.accuracy >= 0.0)) j["accuracy"].fail("a number >= 0");
  }
  if (j.has("unconverged_solver")) v.unconverged_solver = j["unconverged_solver"].boolean();
  if (j.has("options")) {
    const JsonField list = j["options"];
    for (std::size_t i = 0; i < list.size(); ++i) {
      const JsonField o = list.element(i);
      v.options.push_back(
          {o["name"].string(), o["min"].number(), o["max"].number(), o["whole"].boolean()});
    }
  }
  v.description = j.string_or_empty("description");
  return v;
}

std::vector<VariantInfo> manifest_variants(const Json& manifest, const std::string& file) {
  std::vector<VariantInfo> out;
  const JsonField m(manifest, file);
  if (!m.has("variants")) return out;
  const JsonField list = m["variants"];
  for (std::size_t i = 0; i < list.size(); ++i) out.push_back(read_variant_info(list.element(i)));
  return out;
}

}  // namespace modalbench
