// read_ahead (parvo/stream.h): the next band of rows decoded on another thread while the caller
// works on the last one. PNG's inflate is one serial stream and TIFF/EXR bands are decoded between
// the caller's parallel passes; overlapping them is what makes a streamed build as fast as the
// in-memory one, whose reader runs alone first.
#include <parvo/stream.h>

#include <tbb/task_group.h>

#include <algorithm>
#include <memory>
#include <cstring>
#include <vector>

namespace parvo {

namespace {

class AheadReader final : public RowReader {
public:
    AheadReader(std::unique_ptr<RowReader> in, int rows)
        : in_(std::move(in)), rows_(std::max(1, rows)), busy_(std::make_unique<tbb::task_group>()) {
        start();
    }
    ~AheadReader() override {
        try {
            busy_->wait();
        } catch (...) {  // the read's error is the caller's only if it asks for those rows
        }
    }
    const ImageSpec& spec() const override { return in_->spec(); }
    DataType storage() const override { return in_->storage(); }
    int next_row() const override { return next_; }
    bool streamed() const override { return in_->streamed(); }
    std::size_t working_bytes() const override {
        return in_->working_bytes() + 2 * std::size_t(rows_) * in_->row_bytes();
    }

    void read(int n, void* dst) override {
        check_read(n);
        auto* out = static_cast<unsigned char*>(dst);
        const std::size_t rb = in_->row_bytes();
        while (n > 0) {
            if (used_ == have_) take();
            const int k = std::min(n, have_ - used_);
            std::memcpy(out, ready_.data() + std::size_t(used_) * rb, rb * std::size_t(k));
            out += rb * std::size_t(k), used_ += k, next_ += k, n -= k;
        }
    }

private:
    // The band being read becomes the one served; the next is started.
    void take() {
        busy_->wait();  // rethrows the read's error
        ready_.swap(filling_);
        have_ = coming_, used_ = 0;
        start();
    }
    void start() {
        coming_ = std::min(rows_, spec().height - in_->next_row());
        if (coming_ == 0) return;
        filling_.resize(std::size_t(coming_) * in_->row_bytes());
        busy_->run([this] { in_->read(coming_, filling_.data()); });
    }

    std::unique_ptr<RowReader> in_;
    int rows_, next_ = 0, have_ = 0, used_ = 0, coming_ = 0;
    std::vector<unsigned char> ready_, filling_;
    std::unique_ptr<tbb::task_group> busy_;  // a pointer: its destructor may throw, a reader's must not
};

}  // namespace

std::unique_ptr<RowReader> read_ahead(std::unique_ptr<RowReader> in, int rows) {
    if (!in->streamed()) return in;  // read whole at open: nothing to overlap
    if (rows <= 0) rows = std::max(16, int((std::size_t(4) << 20) / std::max<std::size_t>(1, in->row_bytes())));
    return std::make_unique<AheadReader>(std::move(in), rows);
}

}  // namespace parvo
