// Shared by library sources only: not a public header.
#pragma once
#include <parvo/error.h>

#include <string>

namespace parvo::detail {

// Runs f(); an Error from it that names no file is rethrown naming `file` (the input the data
// came from), so the message reads "FILE: reason" like the readers' own.
template <class F>
decltype(auto) naming_file(const std::string& file, F&& f) {
    try {
        return f();
    } catch (const Error& e) {
        if (!e.file().empty()) throw;
        throw Error(file, e);
    }
}

}  // namespace parvo::detail
