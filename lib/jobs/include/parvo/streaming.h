// parvo/streaming.h — whether a tool streams its image in bands or holds it whole (layer: jobs).
//
//   o.streaming = parvo::parse_enum<parvo::Streaming>("auto");
//
// auto: the streamed path when the in-memory working set would exceed the memory cap (and the
// options allow it), else in memory, which is faster for small images; on: streamed, and an
// option that needs the whole image is a usage error naming it; off: in memory. Both paths write
// the same bytes; the report says which ran ("streamed") and its predicted "working_set_bytes".
#pragma once
#include <parvo/enums.h>

namespace parvo {

enum class Streaming { auto_, on, off };
template <> struct EnumNames<Streaming> {
    static constexpr std::string_view what = "streaming mode";
    static constexpr std::pair<Streaming, std::string_view> names[] = {
        {Streaming::auto_, "auto"}, {Streaming::on, "on"}, {Streaming::off, "off"}};
};

}  // namespace parvo
