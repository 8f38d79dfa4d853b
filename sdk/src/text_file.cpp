#include "nearfield/text_file.h"

#include <cstdio>
#include <fstream>

#include "nearfield/error.h"

namespace nearfield {

void write_text_file(const std::string& path, const std::function<void(std::ostream&)>& body) {
    const std::string tmp = path + ".tmp";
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
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw Error("cannot rename into place", path);
    }
}

}  // namespace nearfield
