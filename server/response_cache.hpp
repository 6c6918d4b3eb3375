#pragma once
// The serialised answers of recently served stored objects (race plans, sweeps), by kind and
// id, so that a repeated request is answered without reading the object from SQLite, parsing
// its ~50 kB result, hiding its paths and serialising it again (~2.5 ms of CPU per cached
// plan without it, docs/benchmarks.md "Service"). A hit sends the very bytes the uncached path
// produced for the same record, so answers are byte-identical.
//
// Bounded: least recently used entries are dropped beyond max_bytes (bodies larger than an
// eighth of it are never kept). Only finished ("ready") objects are kept; the store tells the
// cache of every object it changes (ServiceStore::set_object_listener) and the entry goes.
// A fill races with a change: the filler takes a ticket before reading the store and the
// entry is kept only when no change came in between.
#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace pitwall::server {

class ResponseCache {
 public:
  using Body = std::shared_ptr<const std::string>;

  explicit ResponseCache(std::size_t max_bytes) : max_bytes_(max_bytes) {}

  // Taken before the store read whose result is then put().
  std::uint64_t ticket();
  // The body kept for (kind, id), or null; counts a hit or a miss.
  Body find(const std::string& kind, const std::string& id);
  // Keeps `body` unless an object changed (invalidate) since `ticket` was taken.
  void put(const std::string& kind, const std::string& id, std::string body, std::uint64_t ticket);
  void invalidate(const std::string& kind, const std::string& id);

  struct Stats {
    std::uint64_t hits = 0;
    std::uint64_t misses = 0;
    std::uint64_t evictions = 0;
    std::size_t entries = 0;
    std::size_t bytes = 0;
    std::size_t max_bytes = 0;
  };
  Stats stats();

 private:
  struct Entry {
    Body body;
    std::list<std::string>::iterator lru;  // position in lru_ (front: most recent)
  };
  static std::string key_of(const std::string& kind, const std::string& id);
  void erase_locked(std::unordered_map<std::string, Entry>::iterator it);
  void drop_all_locked();

  std::mutex mutex_;
  std::size_t max_bytes_;
  std::size_t bytes_ = 0;
  std::uint64_t generation_ = 0;     // bumped by every invalidation
  std::uint64_t roots_version_ = 0;  // objects.hpp's private roots the bodies were made with
  std::list<std::string> lru_;
  std::unordered_map<std::string, Entry> entries_;
  std::uint64_t hits_ = 0, misses_ = 0, evictions_ = 0;
};

}  // namespace pitwall::server
