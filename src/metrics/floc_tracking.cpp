#include "metrics/floc_tracking.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

namespace flocsim {

const char* to_string(FlocEventKind kind) {
  switch (kind) {
    case FlocEventKind::birth: return "birth";
    case FlocEventKind::death: return "death";
    case FlocEventKind::merge: return "merge";
    case FlocEventKind::split: return "split";
  }
  return "?";
}

namespace {

// One frame's flocs, numbered 0.. in order of their smallest fiber.
struct FrameFlocs {
  std::vector<int> floc_of_fiber;  // -1 isolated
  std::vector<int> size, min_fiber;
};

FrameFlocs frame_flocs(const std::vector<int>& labels) {
  FrameFlocs out;
  out.floc_of_fiber.assign(labels.size(), -1);
  std::map<int, int> local;  // label -> floc
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (labels[f] < 0) continue;
    const auto [it, inserted] = local.try_emplace(labels[f], static_cast<int>(out.size.size()));
    if (inserted) {
      out.size.push_back(0);
      out.min_fiber.push_back(static_cast<int>(f));
    }
    out.floc_of_fiber[f] = it->second;
    ++out.size[static_cast<std::size_t>(it->second)];
  }
  return out;
}

// Flocs in the order new ids are handed out: larger first, then smallest fiber.
std::vector<int> id_order(const FrameFlocs& flocs, const std::vector<int>& candidates) {
  std::vector<int> order = candidates;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    if (flocs.size[ua] != flocs.size[ub]) return flocs.size[ua] > flocs.size[ub];
    return flocs.min_fiber[ua] < flocs.min_fiber[ub];
  });
  return order;
}

}  // namespace

FlocTracking track_flocs(std::span<const std::vector<int>> labels, std::span<const double> strains) {
  if (labels.size() != strains.size())
    throw std::invalid_argument(fmt::format("track_flocs: {} frames of floc labels but {} strains",
                                            labels.size(), strains.size()));
  FlocTracking out;
  if (labels.empty()) return out;
  const std::size_t fibers = labels[0].size();
  int next_id = 0;
  auto note_frame = [&](int k, const std::vector<int>& ids) {
    std::map<int, int> size;
    for (int id : ids)
      if (id >= 0) ++size[id];
    for (const auto& [id, n] : size) {
      FlocLifetime& life = out.lifetimes[static_cast<std::size_t>(id)];
      life.last_frame = k;
      life.last_strain = strains[static_cast<std::size_t>(k)];
      life.max_size = std::max(life.max_size, n);
    }
  };
  auto new_id = [&](int k) {
    FlocLifetime life;
    life.id = next_id;
    life.first_frame = life.last_frame = k;
    life.born_strain = life.last_strain = strains[static_cast<std::size_t>(k)];
    out.lifetimes.push_back(life);
    return next_id++;
  };

  for (std::size_t k = 0; k < labels.size(); ++k) {
    if (labels[k].size() != fibers)
      throw std::invalid_argument(fmt::format(
          "track_flocs: frame {} has floc labels for {} fibers, frame 0 for {}", k,
          labels[k].size(), fibers));
    const int frame = static_cast<int>(k);
    const double strain = strains[k];
    const FrameFlocs now = frame_flocs(labels[k]);
    const auto n_new = now.size.size();
    std::vector<int> id_of(n_new, -1);  // tracked id of each new floc

    if (k == 0) {
      std::vector<int> all(n_new);
      for (std::size_t n = 0; n < n_new; ++n) all[n] = static_cast<int>(n);
      for (int n : id_order(now, all)) id_of[static_cast<std::size_t>(n)] = new_id(frame);
    } else {
      const std::vector<int>& before = out.floc_id[k - 1];
      // Old flocs: tracked ids of the previous frame, with their sizes there.
      std::map<int, int> old_size;
      for (int id : before)
        if (id >= 0) ++old_size[id];
      std::map<std::pair<int, int>, int> overlap;  // (old id, new floc) -> shared fibers
      for (std::size_t f = 0; f < fibers; ++f)
        if (before[f] >= 0 && now.floc_of_fiber[f] >= 0) ++overlap[{before[f], now.floc_of_fiber[f]}];

      std::map<int, int> heir;            // old id -> new floc
      std::vector<int> parent(n_new, -1);  // new floc -> old id
      std::vector<int> parent_share(n_new, 0);
      std::map<int, int> heir_share;
      for (const auto& [key, shared] : overlap) {
        const auto [o, n] = key;
        const auto un = static_cast<std::size_t>(n);
        // heir(o): most shared, then the larger new floc, then its smallest fiber.
        auto h = heir.find(o);
        if (h == heir.end()) {
          heir[o] = n;
          heir_share[o] = shared;
        } else {
          const auto uh = static_cast<std::size_t>(h->second);
          const bool better =
              shared > heir_share[o] ||
              (shared == heir_share[o] &&
               (now.size[un] > now.size[uh] ||
                (now.size[un] == now.size[uh] && now.min_fiber[un] < now.min_fiber[uh])));
          if (better) {
            h->second = n;
            heir_share[o] = shared;
          }
        }
        // parent(n): most shared, then the larger old floc, then the older (smaller) id. The
        // map visits old ids in increasing order, so ">" keeps the older on a full tie.
        const int p = parent[un];
        if (p < 0 || shared > parent_share[un] ||
            (shared == parent_share[un] && old_size[o] > old_size[p])) {
          parent[un] = o;
          parent_share[un] = shared;
        }
      }

      std::vector<int> needs_id;
      for (std::size_t n = 0; n < n_new; ++n) {
        const int p = parent[n];
        if (p >= 0 && heir[p] == static_cast<int>(n))
          id_of[n] = p;
        else
          needs_id.push_back(static_cast<int>(n));
      }
      for (int n : id_order(now, needs_id)) id_of[static_cast<std::size_t>(n)] = new_id(frame);

      std::vector<FlocEvent> events;
      for (std::size_t n = 0; n < n_new; ++n) {
        if (parent[n] < 0) events.push_back({FlocEventKind::birth, frame, strain, {}, {id_of[n]}});
        std::vector<int> merged;
        for (const auto& [o, h] : heir)
          if (h == static_cast<int>(n) || o == parent[n]) merged.push_back(o);
        if (merged.size() >= 2)
          events.push_back({FlocEventKind::merge, frame, strain, merged, {id_of[n]}});
      }
      for (const auto& [o, size] : old_size) {
        const auto h = heir.find(o);
        if (h == heir.end()) {
          events.push_back({FlocEventKind::death, frame, strain, {o}, {}});
          continue;
        }
        std::vector<int> pieces;
        for (std::size_t n = 0; n < n_new; ++n)
          if (parent[n] == o && static_cast<int>(n) != h->second) pieces.push_back(id_of[n]);
        if (pieces.empty()) continue;
        std::sort(pieces.begin(), pieces.end());
        pieces.insert(pieces.begin(), id_of[static_cast<std::size_t>(h->second)]);
        events.push_back({FlocEventKind::split, frame, strain, {o}, pieces});
      }
      std::sort(events.begin(), events.end(), [](const FlocEvent& a, const FlocEvent& b) {
        if (a.kind != b.kind) return a.kind < b.kind;
        const int fa = a.from.empty() ? a.to.front() : a.from.front();
        const int fb = b.from.empty() ? b.to.front() : b.from.front();
        return fa < fb;
      });
      out.events.insert(out.events.end(), events.begin(), events.end());
    }

    std::vector<int> ids(fibers, -1);
    for (std::size_t f = 0; f < fibers; ++f)
      if (now.floc_of_fiber[f] >= 0) ids[f] = id_of[static_cast<std::size_t>(now.floc_of_fiber[f])];
    note_frame(frame, ids);
    out.floc_id.push_back(std::move(ids));
  }
  const int last = static_cast<int>(labels.size()) - 1;
  for (FlocLifetime& life : out.lifetimes) life.alive_at_end = life.last_frame == last;
  return out;
}

namespace {

std::string id_list(const std::vector<int>& ids) {
  std::string s = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", ids[i]);
  return s + "]";
}

}  // namespace

std::string to_json(const FlocTracking& t) {
  std::string s = "{\"events\": [";
  for (std::size_t i = 0; i < t.events.size(); ++i) {
    const FlocEvent& e = t.events[i];
    s += fmt::format("{}{{\"kind\": \"{}\", \"frame\": {}, \"strain\": {}, \"from\": {}, \"to\": {}}}",
                     i ? ", " : "", to_string(e.kind), e.frame, e.strain, id_list(e.from),
                     id_list(e.to));
  }
  s += "], \"lifetimes\": [";
  for (std::size_t i = 0; i < t.lifetimes.size(); ++i) {
    const FlocLifetime& l = t.lifetimes[i];
    s += fmt::format(
        "{}{{\"id\": {}, \"born_strain\": {}, \"last_strain\": {}, \"lifetime\": {}, "
        "\"alive_at_end\": {}, \"max_size\": {}}}",
        i ? ", " : "", l.id, l.born_strain, l.last_strain, l.lifetime(),
        l.alive_at_end ? "true" : "false", l.max_size);
  }
  return s + "]}";
}

}  // namespace flocsim
