// parvo/build_key.h — what an output was made from: tool, version, options and input bytes. (layer: jobs)
//
//   parvo::BuildKey k = parvo::make_build_key("mkmip", "--filter=lanczos3", {"in.png"});
//   img.spec().metadata is stamped:  parvo::stamp_build_key(spec, k.digest(), "out.tx");
//   bool fresh = parvo::recorded_build_key(parvo::probe_image("out.tx").spec) == k.digest();
//
// The digest is XXH3-128 (32 hex digits) of the tool name, parvo's version, the canonical
// option text (what changes the output: never the thread count, the report or the memory
// cap; the caller decides and keeps it order-independent) and each input's checksum, each
// length-prefixed so no two keys share a serialization. file_checksum is XXH3-128 of the
// bytes, read in 8 MiB blocks (≈ 10 GB/s from the page cache). The same key serves `-u` and
// any cache of built files.
// Where it lives: the string attribute "parvo:build_key" (EXR, PNG tEXt) and, since TIFF has
// no tag for parvo: attributes, the word "parvo:build_key=HEX" in ImageDescription (texfile's
// MIP writer and plain TIFF outputs); recorded_build_key reads either.
#pragma once
#include <parvo/image.h>

#include <string>
#include <vector>

namespace parvo {

struct BuildKey {
    std::string tool, version, options;
    std::vector<std::string> input_checksums;  // file_checksum of each input, in order
    std::string digest() const;                // 32 lower-case hex digits
};

// The key of `tool` with `options` on `inputs` (their bytes are read; Error if one is unreadable).
BuildKey make_build_key(const std::string& tool, const std::string& options, const std::vector<std::string>& inputs);

// XXH3-128 of a file's bytes, 32 hex digits.
std::string file_checksum(const std::string& path);

// Records `digest` in `spec` for an output named `output` (any key it held is replaced).
void stamp_build_key(ImageSpec& spec, const std::string& digest, const std::string& output);
// Removes a recorded key (an input's, which must not pass to what is made from it).
void erase_build_key(ImageSpec& spec);
// The digest `spec` records, or "".
std::string recorded_build_key(const ImageSpec& spec);

// True when `output` exists, is newer than every input and records `digest`.
bool up_to_date(const std::string& output, const std::vector<std::string>& inputs, const std::string& digest);

}  // namespace parvo
