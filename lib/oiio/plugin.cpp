// The entry point libparvo looks up after dlopen (oiio_load.cpp).
#include "oiio_internal.h"

extern "C" __attribute__((visibility("default"))) const parvo::detail::OiioPlugin* parvo_oiio_plugin() {
    using namespace parvo::detail;
    static const OiioPlugin table = [] {
        OiioPlugin t;
        t.abi = oiio_plugin_abi;
        t.format_for_extension = format_for_extension;
        t.probe = probe_oiio;
        t.read = read_oiio;
        t.write = write_oiio_unguarded;
        t.write_mip = write_mip_oiio;
        t.write_vdb = write_vdb_file;
        t.read_vdb = read_vdb_oiio;
        return t;
    }();
    return &table;
}
