#include "nearfield/text_file.h"

#include <cstdio>
#include <fstream>

#include "nearfield/atomic_file.h"
#include "nearfield/error.h"

namespace nearfield {

void write_text_file(const std::string& path, const std::function<void(std::ostream&)>& body) {
    const std::string tmp = detail::unique_temp_name(path);
    {
        std::ofstream o(tmp, std::ios::binary);
        if (!o) throw Error("cannot create file", tmp);
        try {
            body(o);
        } catch (...) {
            o.close();
            std::remove(tmp.c_str());
            throw;
        }
        o.flush();
        if (!o) {
            o.close();
            std::remove(tmp.c_str());
            throw Error("cannot write file", tmp);
        }
    }
    detail::commit_file(tmp, path);
}

}  // namespace nearfield
