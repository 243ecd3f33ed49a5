// parvo/cache.h — a content-addressed cache of built files, shared by processes and hosts. (layer: jobs)
//
//   parvo::BuildCache cache("/shared/parvo-cache", 10ull << 30);     // max 0: no eviction
//   const std::string key = parvo::make_build_key("mkmip", text, {"in.png"}).digest();
//   if (!cache.fetch(key, {"out.tx"})) {   // a hit links (or copies) the entry onto out.tx
//       ...build out.tx...
//       cache.insert(key, {"out.tx"});     // then evicts least recently used entries over max
//   }
//
// The key is the caller's (build_key.h: tool, version, options that change the output, input
// bytes); the cache only stores and serves files under it. One entry holds every output of one
// job, in the order the job names them; they are served by position, so the destination names
// may differ from the ones inserted.
//
// Layout of DIR (docs/pipelines.md, "Shared cache"):
//   DIR/entries/KK/KEY/manifest.json   {"key", "files": [{"size", "xxh3"}...]}; its mtime is the last use
//   DIR/entries/KK/KEY/0, 1, ...       the outputs (KK: the key's first two hex digits)
//   DIR/tmp/                           entries being inserted or removed (named with pid and a random tag)
//   DIR/lock                           flock'd while evicting
// Concurrency: an entry appears by one rename of its complete directory, so a reader sees all of
// it or nothing; two processes inserting one key both succeed (the second rename finds the entry
// and drops its copy). Removal renames the entry into tmp/ first. fetch links each file to a
// temporary beside its destination, checks its size and XXH3 against the manifest, then renames
// all into place: a damaged or vanished entry is a miss (a damaged one is removed), never a
// partial or wrong output. A hard link shares the entry's inode, so fetch sets the served file's
// mtime to now (Ninja and -u compare output mtimes with inputs); across filesystems it copies.
// Pitfall: editing a served output in place edits the entry; the checksum catches it on the next
// fetch, which then rebuilds.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace parvo {

class BuildCache {
public:
    // Creates DIR, DIR/entries and DIR/tmp as needed (Error when it cannot). max_bytes 0: no limit.
    explicit BuildCache(std::string dir, std::uint64_t max_bytes = 0);

    // Serves entry `key` onto `outputs` (one per file of the entry, each replaced atomically).
    // False on a miss: absent, damaged (then removed) or of another file count.
    bool fetch(const std::string& key, const std::vector<std::string>& outputs) const;

    // Stores the existing files `outputs` as entry `key` (linked when the filesystem allows,
    // else copied), then evicts down to max_bytes, never this entry. A present key is kept.
    void insert(const std::string& key, const std::vector<std::string>& outputs) const;

    struct Usage {
        std::size_t entries = 0;
        std::uint64_t bytes = 0;
    };
    Usage usage() const;
    // Removes least recently used entries until the total is at most max_bytes (keeping `keep`);
    // also drops tmp/ leftovers older than an hour. Returns the entries removed.
    std::size_t evict(const std::string& keep = "") const;

    const std::string& dir() const { return dir_; }
    std::string entry_path(const std::string& key) const;  // DIR/entries/KK/KEY

private:
    std::string dir_;
    std::uint64_t max_bytes_;
    void remove_entry(const std::string& path) const;
};

}  // namespace parvo
