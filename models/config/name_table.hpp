// One name table per variant enum: the parameter registry (Registry::add_enum),
// validation and the factories all read the same table, so a variant's name
// is spelled in one place.  A variant enum E provides, in its own namespace,
//     const NameTable<E>& names(E);      // the table; the argument is a tag
// and these templates find it by argument-dependent lookup.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sehdr::config {

template <class E>
using NameTable = std::vector<std::pair<E, std::string>>;

// The name of a value ("?" for a value outside its table, e.g. a bad cast).
template <class E>
std::string name(E e)
{
    for (const auto& [v, n] : names(e))
        if (v == e) return n;
    return "?";
}

// The value of a name; false when the table has no such name.
template <class E>
bool from_name(const std::string& text, E& out)
{
    for (const auto& [v, n] : names(E{}))
        if (n == text) {
            out = v;
            return true;
        }
    return false;
}

// Every name of E, in table order.
template <class E>
std::vector<std::string> name_list()
{
    std::vector<std::string> l;
    for (const auto& [v, n] : names(E{})) l.push_back(n);
    return l;
}

// "a, b, c": the names of E for messages.
template <class E>
std::string name_list_text()
{
    std::string s;
    for (const auto& n : name_list<E>()) s += (s.empty() ? "" : ", ") + n;
    return s;
}

// True when e is one of the table's values.
template <class E>
bool in_table(E e)
{
    for (const auto& [v, n] : names(e))
        if (v == e) return true;
    return false;
}

}  // namespace sehdr::config
