// parvo/enums.h — names for every mode enum, so parsing, printing and --help share one list. (layer: core)
//
// Usage: specialise EnumNames<E> with a static `names` array of {value, "name"} pairs, then
//   parvo::to_string(Filter::lanczos3)      -> "lanczos3"
//   parvo::parse_enum<Filter>("lanczos3")   -> Filter::lanczos3 (throws UsageError listing choices)
//   parvo::enum_choices<Filter>()           -> {"box", "triangle", ...}
#pragma once
#include <parvo/error.h>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace parvo {

template <class E>
struct EnumNames;  // specialise: static constexpr std::pair<E, std::string_view> names[] = {...};

template <class E>
std::string_view to_string(E e) {
    for (const auto& [v, n] : EnumNames<E>::names)
        if (v == e) return n;
    return "?";
}

template <class E>
std::vector<std::string> enum_choices() {
    std::vector<std::string> out;
    for (const auto& p : EnumNames<E>::names) out.emplace_back(p.second);
    return out;
}

template <class E>
std::string enum_choice_list() {
    std::string s;
    for (const auto& c : enum_choices<E>()) s += (s.empty() ? "" : ", ") + c;
    return s;
}

template <class E>
E parse_enum(std::string_view name, std::string_view what = EnumNames<E>::what) {
    for (const auto& [v, n] : EnumNames<E>::names)
        if (n == name) return v;
    throw UsageError(std::string(what) + " '" + printable(name) + "' is not one of: " +
                     enum_choice_list<E>());
}

}  // namespace parvo
