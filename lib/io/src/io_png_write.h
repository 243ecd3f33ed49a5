// io_png_write.h — parvo's own PNG writer (io_png_write.cpp). Shared by the io sources only.
//
// write_image and write_image_into send .png outputs here; PARVO_PNG_OIIO=1 keeps OIIO's writer
// (tests compare the two):
//
//   if (!detail::write_png(temp, shown, rows_of(img), opt)) detail::write_oiio(temp, shown, img, opt);
//   auto sink = detail::png_row_sink(temp, shown, spec, storage, opt);  // RowWriter: rows as they come
//   if (sink) { sink->write(n, rows); ...; sink->finish(); }
//
// The file is the one OIIO 2.4 writes but for its IDAT bytes: the same chunks before the pixels
// (IHDR, gAMA + sRGB + cHRM or gAMA, oFFs, pHYs, tIME, tEXt, in libpng's order) and the same
// samples (OIIO's float conversion and rounding, its channel and alpha rules), so both readers
// read back the same spec and pixels. Rows are filtered with libpng's heuristic and deflated in
// bands of about 256 KiB on oneTBB, joined into one zlib stream. Both calls feed bands into one
// encoder (write_png: pointers into the rows given; the sink: each band's rows copied with the
// rows above it that its filters and dictionary read), so the sink's file is write_png's byte
// for byte: the head chunks at once, each band's IDAT once it and those before it are encoded
// (at most 2 × threads + 1 bands in flight), the last closing the zlib stream with the
// combined Adler-32, then IEND.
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
// - Memory beyond the rows: about 2 × threads + 1 compressed bands in flight and, per thread,
//   a band converted and filtered plus zlib's state (~2 MiB a thread in all); the sink also
//   holds each slot's rows in the input type (png_sink_bytes counts it all).
// - png_row_sink and png_sink_bytes decline (null, nullopt) exactly where write_png does.
#pragma once
#include "io_internal.h"

#include <memory>
#include <optional>
#include <string>

namespace parvo::detail {

bool write_png(const std::string& file, const std::string& shown, const ImageRows& img, const WriteOptions& opt);
std::unique_ptr<RowSink> png_row_sink(const std::string& file, const std::string& shown, const ImageSpec& s,
                                      DataType storage, const WriteOptions& opt);
std::optional<std::size_t> png_sink_bytes(const std::string& file, const ImageSpec& s, DataType storage,
                                          const WriteOptions& opt);

// io_png_head.cpp: the signature and every chunk before IDAT (nullopt: metadata OIIO must
// decide); OIIO's conversion thread count ($OPENIMAGEIO_THREADS, $CUE_THREADS, the hardware's).
std::optional<std::string> png_head(const ImageSpec& s, DataType type, int channels);
int oiio_threads();

}  // namespace parvo::detail
