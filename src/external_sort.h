// SPDX-License-Identifier: MIT
// ExternalSorter<R, Less>: sorts more fixed-size records than the memory budget holds (Knuth, TAOCP
// vol. 3, 5.4: replacement by runs, then a k-way merge; Aggarwal and Vitter 1988 for the I/O model).
//
// Method: records are pushed into a run buffer of budget bytes; a full buffer is sorted in parallel
// (tbb::parallel_sort) and written to a run file in the scratch directory. merge() then reads every
// run through its own block of budget / (k + 1) bytes and merges them with a small heap, handing each
// record to the sink in order; when there are more runs than blocks of at least 4 KiB fit the budget,
// groups of runs are first merged into longer runs (more passes). A result that fits one run never
// touches the disk. Less must be a strict total order on the records pushed (make keys unique with an
// index): then the output does not depend on the budget, the run boundaries or the thread count.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <tbb/parallel_sort.h>

#include "scratch_dir.h"
#include "status.h"

namespace qlod {

struct ExternalSortStats {
    uint64_t records = 0;         // records pushed
    uint32_t runs = 0;            // sorted runs written (0 when everything fitted in memory)
    uint32_t merge_passes = 0;    // passes over the data on disk (1 for a single k-way merge)
    size_t peak_run_bytes = 0;    // largest run buffer used
    uint64_t bytes_written = 0;   // bytes written to run files
};

namespace detail {

// One run file: records appended with write(2), read back in blocks with pread(2). Untyped.
class RunFile {
public:
    RunFile() = default;
    ~RunFile() { close(); }
    RunFile(const RunFile&) = delete;
    RunFile& operator=(const RunFile&) = delete;
    Status create(ScratchDir& dir, const std::string& name);
    Status append(const void* data, size_t bytes);  // ENOSPC named as "no space left" in the scratch dir
    Status read(uint64_t offset, void* data, size_t bytes) const;
    uint64_t size() const { return size_; }
    void close();  // closes and unlinks the file

private:
    int fd_ = -1;
    std::string path_, what_;
    uint64_t size_ = 0;
    const ScratchDir* dir_ = nullptr;
};

}  // namespace detail

template <class R, class Less>
class ExternalSorter {
public:
    static constexpr size_t kMinBlockBytes = 4096;

    ExternalSorter(ScratchDir& dir, std::string name, size_t budget_bytes, Less less = Less())
        : dir_(dir), name_(std::move(name)), less_(less) {
        budget_ = std::max<size_t>(budget_bytes, 4 * kMinBlockBytes);
        cap_ = std::max<size_t>(budget_ / sizeof(R), 16);
    }

    // Appends one record (amortised O(1); a full run buffer is sorted and spilled here).
    void push(const R& r) {
        if (buf_.size() == cap_) spill();
        if (buf_.capacity() == 0) buf_.reserve(cap_);  // untouched pages cost nothing until filled
        buf_.push_back(r);
        ++stats_.records;
    }

    // Calls sink(const R&) for every record pushed, in order. The first I/O error stops it.
    template <class Sink>
    Status merge(Sink&& sink) {
        if (!status_) return status_;
        if (runs_.empty()) {  // everything fitted in memory
            sort_buffer();
            for (const R& r : buf_) sink(r);
            std::vector<R>().swap(buf_);
            return Status::ok();
        }
        if (!buf_.empty()) spill();
        std::vector<R>().swap(buf_);
        if (!status_) return status_;
        const size_t fan_in = std::max<size_t>(2, budget_ / kMinBlockBytes - 1);
        std::vector<Run> runs = std::move(runs_);
        detail::RunFile* file = &files_[cur_];
        while (runs.size() > fan_in) {  // intermediate passes: groups of fan_in runs into longer runs
            detail::RunFile& next = files_[cur_ ^ 1];
            Status s = next.create(dir_, name_ + ".runs" + std::to_string(++stats_.merge_passes));
            if (!s) return s;
            std::vector<Run> longer;
            std::vector<R> out;
            const size_t out_cap = std::max<size_t>(1, kMinBlockBytes / sizeof(R)) * 4;
            out.reserve(out_cap);
            for (size_t g = 0; g < runs.size() && s; g += fan_in) {
                const size_t ge = std::min(runs.size(), g + fan_in);
                Run merged{next.size() / sizeof(R), 0};
                Status ws;  // the first write error of this group
                s = merge_runs(*file, runs.data() + g, ge - g, fan_in + 1, [&](const R& r) {
                    out.push_back(r);
                    ++merged.count;
                    if (out.size() == out_cap) {
                        if (ws) ws = next.append(out.data(), out.size() * sizeof(R));
                        out.clear();
                    }
                });
                if (s && !ws) s = ws;
                if (s && !out.empty()) s = next.append(out.data(), out.size() * sizeof(R));
                out.clear();
                longer.push_back(merged);
            }
            if (!s) return s;
            stats_.bytes_written += next.size();
            file->close();
            cur_ ^= 1;
            file = &files_[cur_];
            runs = std::move(longer);
        }
        ++stats_.merge_passes;
        Status s = merge_runs(*file, runs.data(), runs.size(), runs.size() + 1, sink);
        file->close();
        return s;
    }

    const ExternalSortStats& stats() const { return stats_; }

private:
    struct Run {
        uint64_t first;  // index of its first record in the run file
        uint64_t count;
    };

    void sort_buffer() {
        tbb::parallel_sort(buf_.begin(), buf_.end(), less_);
        stats_.peak_run_bytes = std::max(stats_.peak_run_bytes, buf_.size() * sizeof(R));
    }

    void spill() {
        sort_buffer();
        if (status_) {
            if (runs_.empty()) status_ = files_[cur_].create(dir_, name_ + ".runs0");
            if (status_) {
                runs_.push_back({files_[cur_].size() / sizeof(R), buf_.size()});
                status_ = files_[cur_].append(buf_.data(), buf_.size() * sizeof(R));
                stats_.bytes_written += buf_.size() * sizeof(R);
                ++stats_.runs;
            }
        }
        buf_.clear();
    }

    // k-way merge of runs[0, n) of file, each read through a block of budget_ / blocks bytes.
    template <class Sink>
    Status merge_runs(const detail::RunFile& file, const Run* runs, size_t n, size_t blocks, Sink&& sink) {
        const size_t block = std::max<size_t>(1, budget_ / blocks / sizeof(R));
        struct Cursor {
            uint64_t next, end;  // records of the run not yet loaded
            size_t pos = 0, len = 0;
        };
        std::vector<Cursor> cur(n);
        std::vector<R> mem(n * block);
        auto load = [&](size_t i) -> Status {
            Cursor& c = cur[i];
            const size_t k = size_t(std::min<uint64_t>(block, c.end - c.next));
            c.pos = 0;
            c.len = k;
            if (k == 0) return Status::ok();
            Status s = file.read(c.next * sizeof(R), mem.data() + i * block, k * sizeof(R));
            c.next += k;
            return s;
        };
        // Heap of run indices, smallest current record on top; equal records: the earlier run first.
        std::vector<uint32_t> heap;
        auto top_of = [&](uint32_t i) -> const R& { return mem[i * block + cur[i].pos]; };
        auto after = [&](uint32_t a, uint32_t b) {  // true when a comes after b
            const R& ra = top_of(a);
            const R& rb = top_of(b);
            if (less_(rb, ra)) return true;
            if (less_(ra, rb)) return false;
            return a > b;
        };
        for (size_t i = 0; i < n; ++i) {
            cur[i].next = runs[i].first;
            cur[i].end = runs[i].first + runs[i].count;
            Status s = load(i);
            if (!s) return s;
            if (cur[i].len) heap.push_back(uint32_t(i));
        }
        std::make_heap(heap.begin(), heap.end(), after);
        while (!heap.empty()) {
            std::pop_heap(heap.begin(), heap.end(), after);
            const uint32_t i = heap.back();
            sink(top_of(i));
            if (++cur[i].pos == cur[i].len) {
                Status s = load(i);
                if (!s) return s;
                if (cur[i].len == 0) {
                    heap.pop_back();
                    continue;
                }
            }
            std::push_heap(heap.begin(), heap.end(), after);
        }
        return Status::ok();
    }

    ScratchDir& dir_;
    std::string name_;
    Less less_;
    size_t budget_ = 0, cap_ = 0;
    std::vector<R> buf_;
    std::vector<Run> runs_;
    detail::RunFile files_[2];
    int cur_ = 0;
    Status status_;
    ExternalSortStats stats_;
};

}  // namespace qlod
