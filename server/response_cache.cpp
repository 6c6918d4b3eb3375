#include "server/response_cache.hpp"

#include "server/objects.hpp"

namespace pitwall::server {

std::string ResponseCache::key_of(const std::string& kind, const std::string& id) {
  return kind + '/' + id;  // neither contains '/': kinds are ours, ids hex
}

void ResponseCache::erase_locked(std::unordered_map<std::string, Entry>::iterator it) {
  bytes_ -= it->second.body->size();
  lru_.erase(it->second.lru);
  entries_.erase(it);
}

void ResponseCache::drop_all_locked() {
  entries_.clear();
  lru_.clear();
  bytes_ = 0;
  ++generation_;
}

std::uint64_t ResponseCache::ticket() {
  std::lock_guard lock(mutex_);
  // A new private root changes what public_document hides: bodies made before are stale.
  if (const auto v = private_roots_version(); v != roots_version_) {
    roots_version_ = v;
    drop_all_locked();
  }
  return generation_;
}

ResponseCache::Body ResponseCache::find(const std::string& kind, const std::string& id) {
  std::lock_guard lock(mutex_);
  if (const auto v = private_roots_version(); v != roots_version_) {
    roots_version_ = v;
    drop_all_locked();
  }
  const auto it = entries_.find(key_of(kind, id));
  if (it == entries_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return it->second.body;
}

void ResponseCache::put(const std::string& kind, const std::string& id, std::string body,
                        std::uint64_t ticket) {
  if (body.size() > max_bytes_ / 8) return;
  std::lock_guard lock(mutex_);
  if (private_roots_version() != roots_version_ || ticket != generation_) return;
  const auto key = key_of(kind, id);
  if (const auto it = entries_.find(key); it != entries_.end()) erase_locked(it);
  while (!lru_.empty() && bytes_ + body.size() > max_bytes_) {
    erase_locked(entries_.find(lru_.back()));
    ++evictions_;
  }
  lru_.push_front(key);
  bytes_ += body.size();
  entries_.emplace(key, Entry{std::make_shared<const std::string>(std::move(body)), lru_.begin()});
}

void ResponseCache::invalidate(const std::string& kind, const std::string& id) {
  std::lock_guard lock(mutex_);
  ++generation_;
  if (const auto it = entries_.find(key_of(kind, id)); it != entries_.end()) erase_locked(it);
}

ResponseCache::Stats ResponseCache::stats() {
  std::lock_guard lock(mutex_);
  return {hits_, misses_, evictions_, entries_.size(), bytes_, max_bytes_};
}

}  // namespace pitwall::server
