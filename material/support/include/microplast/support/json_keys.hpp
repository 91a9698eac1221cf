// The one rule for unknown keys in the project's JSON inputs (parameter files, DEM scenarios,
// calibration files, calibration manifests, the driver's path files): a key outside the allowed set is an input error
// naming the file, the key's place and the allowed keys, so that a misspelt key is never
// ignored in favour of a default. Until session 25 each reader had its own copy.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "microplast/support/error.hpp"

namespace microplast {

/// Throws InputError(file, where.key, "unknown field; allowed: a, b, ...") for the first key of
/// `object` that `allowed` does not hold (`where` empty: the key alone). `Keys` is any range of
/// strings or string_views (a std::set, a std::vector, an initializer_list). A non-object is
/// left to the caller.
template <class Keys>
void reject_unknown_keys(const nlohmann::json& object, const Keys& allowed, const std::string& file,
                         const std::string& where) {
  if (!object.is_object()) return;
  for (const auto& item : object.items()) {
    const std::string& key = item.key();
    bool known = false;
    for (const auto& a : allowed) known = known || std::string_view(a) == key;
    if (known) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    throw InputError(file, where.empty() ? key : where + "." + key, "unknown field; allowed: " + list);
  }
}

inline void reject_unknown_keys(const nlohmann::json& object, std::initializer_list<std::string_view> allowed,
                                const std::string& file, const std::string& where) {
  reject_unknown_keys<std::initializer_list<std::string_view>>(object, allowed, file, where);
}

}  // namespace microplast
