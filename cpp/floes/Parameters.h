// The one table of validated parameters: for each, its group (the object it belongs to), its name
// as in the docs, unit, symbol, description and allowed range (open or closed ends; an upper or
// lower end may be a multiple of another parameter of the same group, as thickness_spread <
// 2 × thickness). The C++ validate() functions check against it; Python reads it through
// floes._core.parameter_ranges() for its classes, the case-file models and the docs
// (docs/contacts.md, docs/case-files.md), so a range is written here and nowhere else.
#pragma once

#include "floes/common.h"

#include <limits>
#include <string>
#include <vector>

namespace floes {

/// One end of a range relative to another parameter of the same group: factor × that parameter.
struct RelativeEnd {
  std::string parameter;  // empty: the end is the fixed number
  double factor = 1.0;
};

struct Parameter {
  std::string group;        // "material", "bond_type", "simulation", "box", "drag", or a contact
                            // law's name ("linear") for the law's parameters
  std::string name;         // as in the docs and the Python API
  std::string unit;         // SI, "" for dimensionless
  std::string symbol;       // as in docs/model.md
  std::string description;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;  // an infinite end is always open
  RelativeEnd lo_of, hi_of;  // a relative end replaces lo / hi
  bool integer = false;
  std::vector<std::string> choices;  // a name chosen among these (no numeric range); first: default

  /// The ends for a given value of the related parameter (ignored unless an end is relative).
  double lower(double ref = 0.0) const { return lo_of.parameter.empty() ? lo : lo_of.factor * ref; }
  double upper(double ref = 0.0) const { return hi_of.parameter.empty() ? hi : hi_of.factor * ref; }
  bool contains(double v, double ref = 0.0) const;
  /// "(0, 1]", "[0, 2)" (with the relative end evaluated at `ref`); "(-inf, inf)" when unbounded.
  std::string range_text(double ref = 0.0) const;
  /// "[0, 2 × thickness)": the range with relative ends named (the docs' form).
  std::string range_symbolic() const;
  /// " (below 2 × thickness)": what a relative end means, for messages ("" without one);
  /// `ref_label` names the related parameter instead of its table name ("lo[0]").
  std::string relation_text(const std::string& ref_label = "") const;

  /// Throws ParameterError unless v is finite and in range: "<label> = v unit is not allowed; it
  /// must lie in (0, inf) unit". `label` defaults to "<group>: <name>".
  void check(double v, double ref = 0.0, const std::string& label = "",
             const std::string& ref_label = "") const;
  /// Throws ParameterError unless v is one of `choices`.
  void check_choice(const std::string& v, const std::string& label = "") const;
};

/// Every parameter, grouped, in documentation order.
const std::vector<Parameter>& parameter_table();

/// The entry of group.name; throws std::logic_error when the table has none (a programming error).
const Parameter& parameter(const std::string& group, const std::string& name);

/// The entries of one group, in table order.
std::vector<Parameter> parameter_group(const std::string& group);

/// `%g`, as Python formats the ends of a range ("1e+06", "0.5", "inf").
std::string format_g(double v);

/// A value in a message: `%g` when that reads back exactly, else the fewest digits that do
/// ("1.0000000000000002"); floes._validate formats values the same way.
std::string format_value(double v);

}  // namespace floes
