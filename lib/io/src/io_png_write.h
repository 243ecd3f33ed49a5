// io_png_write.h — parvo's own PNG writer (io_png_write.cpp). Shared by the io sources only.
//
// write_image and write_image_into send .png outputs here; PARVO_PNG_OIIO=1 keeps OIIO's writer
// (tests compare the two):
//
//   if (!detail::write_png(temp, shown, img, opt)) detail::write_oiio(temp, shown, img, opt);
//
// The file is the one OIIO 2.4 writes but for its IDAT bytes: the same chunks before the pixels
// (IHDR, gAMA + sRGB + cHRM or gAMA, oFFs, pHYs, tIME, tEXt, in libpng's order) and the same
// samples (OIIO's float conversion and rounding, its channel and alpha rules), so both readers
// read back the same spec and pixels. Rows are filtered with libpng's heuristic and deflated in
// bands of about 256 KiB on oneTBB, joined into one zlib stream.
//
// Pitfalls:
// - Returns false, having written nothing, where OIIO must decide: a name not ending in .png,
//   no or more than 4 channels, tiles asked for, a row over 256 MiB, or metadata libpng maps
//   or rewrites in ways not copied here (XResolution, YResolution, PixelAspectRatio,
//   ICCProfile, png:* keys, oiio:* keys not in lower case, keys equal but for case, keys
//   libpng's keyword rules would change).
// - WriteOptions::compression: "" or "zip" (zlib's run-length strategy: here as small as
//   OIIO's level 6 at a tenth of its time; "rle" too), "zip:1" ... "zip:9" (zlib's levels),
//   "none" (stored), and OIIO's strategy names "default", "filtered", "huffman", "fixed" (at
//   its level 6). Anything else is a UsageError, also when the file then goes to OIIO.
// - Memory beyond the image: about 2 × threads + 1 compressed bands in flight and, per
//   thread, a band converted and filtered plus zlib's state (~2 MiB a thread in all).
#pragma once
#include <parvo/io.h>

#include <string>

namespace parvo::detail {

bool write_png(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt);

}  // namespace parvo::detail
