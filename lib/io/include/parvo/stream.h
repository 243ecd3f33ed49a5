// parvo/stream.h — images read and written row by row, top to bottom, without holding them. (layer: io)
//
//   auto in = parvo::RowReader::open("big.exr");           // header only; no pixels yet
//   std::vector<unsigned char> band(in->spec().width * in->spec().channels * type_size(in->storage()) * 64);
//   while (in->next_row() < in->spec().height) {
//       const int n = std::min(64, in->spec().height - in->next_row());
//       in->read(n, band.data());                            // rows [next_row, next_row + n)
//   }
//
// The rows are bit for bit those of read_image(path, ro): same spec, metadata, colour space,
// storage type (ReadOptions::keep_storage false gives float32 as read_image does) and, for
// files read_image refuses outright, the same error at open(). Streamed without the image:
// - OpenEXR scanline (the chunks covering a band, a few chunks at a time, decoded in parallel)
//   and tiled (one row of tiles at a time), through OpenEXR's C core;
// - TIFF strips (several strips a band, in parallel) and tiles (one row of tiles), libtiff;
// - PNG that parvo's own reader takes (8/16-bit grey, grey+alpha, RGB, RGBA, not interlaced):
//   one zlib inflate stream over the IDAT chunks, rows unfiltered one at a time.
// Standard input ("-") and named pipes are copied once per process to an unlinked file in
// $TMPDIR (disk, not memory; refused beyond its free space less 64 MiB) that every later open
// of the same name reads, so a second pass over a pipe works. Anything else (palette or
// interlaced PNG, the TIFF kinds parvo leaves to OIIO, other formats) is read whole by
// read_image at open(): working_bytes() then counts the whole image, so a caller with a
// memory budget can tell.
//
// Bounds: working_bytes() is the band (EXR: max(chunk lines × 4, 64) rows or one tile row;
// TIFF: rows per strip × 2 × threads or one tile row; PNG: 64 KiB of rows, two more and 128 KiB of input) plus
// codec state. ReadOptions::max_memory caps that working set, not the image.
//
// Pitfalls:
// - Damage inside the pixel data shows up in read(), not open(), as parvo::Error "FILE: ...";
//   for PNG that error is parvo's ("corrupt PNG data (...)") where read_image would have passed
//   the damaged file to OIIO and quoted libpng. A failed read leaves the reader unusable.
// - read(n) past the last row is std::logic_error (a caller's bug, not the file's).
#pragma once
#include <parvo/io.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace parvo {

// Rows of one image, top to bottom, read in bands without holding the image.
class RowReader {
public:
    static std::unique_ptr<RowReader> open(const std::string& path, const ReadOptions& ro = {});
    virtual ~RowReader() = default;
    virtual const ImageSpec& spec() const = 0;
    virtual DataType storage() const = 0;  // the type rows come in (what read_image keeps)
    virtual int next_row() const = 0;       // rows [0, next_row) delivered so far
    // The next n rows, interleaved, width × channels samples of storage() each, into dst.
    virtual void read(int n, void* dst) = 0;
    virtual std::size_t working_bytes() const = 0;  // memory it holds besides dst
    virtual bool streamed() const = 0;              // false: read whole at open()
    std::size_t row_bytes() const {
        return std::size_t(spec().width) * std::size_t(spec().channels) * type_size(storage());
    }

protected:
    void check_read(int n) const;  // read(n)'s contract: n of the rows left, else std::logic_error
};

// `in` with its next `rows` rows (0: about 4 MiB of them, at least 16) read on another thread
// while the caller works on the last ones (a reader read whole at open is returned as it is):
// the decode overlaps the caller's passes. working_bytes() adds the two bands; a read error
// surfaces in the read() that needs those rows.
std::unique_ptr<RowReader> read_ahead(std::unique_ptr<RowReader> in, int rows = 0);

// An image written row by row, top to bottom, atomically: nothing appears at `path` until
// close() (temporary + rename, AtomicOutput); destroyed without close() (an exception, a
// producer's error), it leaves no output. The bytes are write_image's for the same image and
// options. Streamed, at most 2 × threads + 1 bands in flight, encoded in parallel as rows arrive:
// - plain scanline OpenEXR in zip, zips or none (the chunks of a band);
// - TIFF strips that parvo's TIFF writer writes (.tif/.tiff/.tx; zip: bands of about 256 KiB
//   of strips deflated in parallel; none and lzw: a strip at a time, in order);
// - PNG that parvo's own writer takes (1-4 channels, no tiles, metadata it maps itself: see
//   write_image's PNG rules): the head chunks at create(), then an IDAT a band of about
//   256 KiB of filtered rows as soon as it and those before it are encoded; each band keeps a
//   copy of the rows above it that its filters and deflate dictionary read. Same conversion,
//   rounding and division by alpha as write_image, one encoder for both.
// Every other output (tiled TIFF, JPEG or PackBits TIFF, what OIIO writes) is collected whole and written by
// write_image at close(): streamed() false, working_bytes() the image.
//
//   auto out = parvo::RowWriter::create("out.exr", spec, parvo::DataType::half);
//   for (...) out->write(n, rows);                           // width × channels samples each
//   out->close();
class RowWriter {
public:
    // `spec` as write_image's image would carry it (size, channels, names, windows, metadata,
    // original_type); rows come in `storage`.
    static std::unique_ptr<RowWriter> create(const std::string& path, const ImageSpec& spec, DataType storage,
                                             const WriteOptions& wo = {});
    virtual ~RowWriter() = default;
    virtual void write(int n, const void* src) = 0;  // the next n rows (std::logic_error past the end)
    virtual void close() = 0;                        // every row written: the file appears
    virtual int next_row() const = 0;
    virtual std::size_t working_bytes() const = 0;
    virtual bool streamed() const = 0;
};

// The working set of RowWriter::create(path, spec, storage, wo) when it would stream, else
// nullopt (it would hold the image); no file is touched.
std::optional<std::size_t> row_writer_bytes(const std::string& path, const ImageSpec& spec, DataType storage,
                                            const WriteOptions& wo = {});

}  // namespace parvo
