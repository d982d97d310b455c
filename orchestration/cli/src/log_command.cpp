// felis log compare: are two recordings the same on some topics? What the determinism of a
// lock-step run (SPEC §3) is checked with: each topic's messages, taken as sets ordered by their
// header stamp (writers interleave differently from run to run; each one's messages must not
// differ), byte for byte.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "commands.h"
#include "felis/record/mcap.h"

namespace felis::cli {
namespace {

using Stamped = std::pair<std::int64_t, std::string>;

// Protobuf varint at `p` (advanced past it); nullopt when cut short.
std::optional<std::uint64_t> varint(const std::uint8_t*& p, const std::uint8_t* end) {
  std::uint64_t v = 0;
  for (int shift = 0; p < end && shift < 64; shift += 7) {
    const std::uint8_t b = *p++;
    v |= std::uint64_t{b & 0x7fu} << shift;
    if ((b & 0x80u) == 0) return v;
  }
  return std::nullopt;
}

// header.stamp_ns of a felis message (field 1, its field 1), without its schema; nullopt when
// the message does not start with one.
std::optional<std::int64_t> header_stamp(const std::vector<std::uint8_t>& data) {
  const std::uint8_t* p = data.data();
  const std::uint8_t* end = p + data.size();
  if (p == end || *p != 0x0a) return std::nullopt;  // field 1, length-delimited
  ++p;
  const auto len = varint(p, end);
  if (!len || *len > static_cast<std::uint64_t>(end - p)) return std::nullopt;
  const std::uint8_t* header_end = p + *len;
  if (p == header_end) return 0;  // empty header: stamp 0
  if (*p != 0x08) return 0;       // no stamp field first: stamp 0
  ++p;
  const auto v = varint(p, header_end);
  if (!v) return std::nullopt;
  return static_cast<std::int64_t>(*v);
}

std::map<std::string, std::vector<Stamped>> by_topic(const record::McapContents& c, const std::set<std::string>& topics,
                                                     bool all) {
  std::map<std::string, std::vector<Stamped>> out;
  for (const auto& m : c.messages) {
    const auto ch = c.channels.find(m.channel_id);
    if (ch == c.channels.end()) continue;
    const std::string& topic = ch->second.topic;
    if (!all && !topics.count(topic)) continue;
    const auto stamp = header_stamp(m.data);
    out[topic].emplace_back(stamp ? *stamp : static_cast<std::int64_t>(m.log_time),
                            std::string(m.data.begin(), m.data.end()));
  }
  for (auto& [topic, v] : out) std::sort(v.begin(), v.end());
  return out;
}

}  // namespace

int log_compare(const LogCompareOptions& o) {
  record::McapContents a, b;
  try {
    a = record::read_mcap(o.a);
    b = record::read_mcap(o.b);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "felis log compare: %s\n", e.what());
    return kExitUsage;
  }
  for (const auto* c : {&a, &b})
    if (!c->complete) std::fprintf(stderr, "felis log compare: warning: %s\n", c->problem.c_str());
  std::set<std::string> topics(o.topics.begin(), o.topics.end());
  if (topics.empty() && !o.all) topics.insert("/actuators/joint_commands");
  const auto ta = by_topic(a, topics, o.all);
  const auto tb = by_topic(b, topics, o.all);
  std::set<std::string> names;
  for (const auto* t : {&ta, &tb})
    for (const auto& [name, v] : *t) names.insert(name);
  if (!o.all)
    for (const auto& name : topics) names.insert(name);

  bool same = true;
  for (const auto& name : names) {
    static const std::vector<Stamped> kNone;
    const auto ia = ta.find(name), ib = tb.find(name);
    const auto& va = ia == ta.end() ? kNone : ia->second;
    const auto& vb = ib == tb.end() ? kNone : ib->second;
    if (va.empty() && vb.empty()) {
      std::printf("%s: in neither log\n", name.c_str());
      same = false;
      continue;
    }
    // The first stamp at which the two differ: the sorted lists part there.
    const auto [pa, pb] = std::mismatch(va.begin(), va.end(), vb.begin(), vb.end());
    if (pa == va.end() && pb == vb.end()) {
      std::printf("%s: %zu messages, identical\n", name.c_str(), va.size());
      continue;
    }
    same = false;
    const std::int64_t at = pa == va.end() ? pb->first : pb == vb.end() ? pa->first : std::min(pa->first, pb->first);
    const auto before = [at](const std::vector<Stamped>& v) {
      return std::lower_bound(v.begin(), v.end(), Stamped{at, {}}) - v.begin();
    };
    std::printf("%s: %zu and %zu messages, differ from stamp %s s on (%td and %td identical messages before)\n",
                name.c_str(), va.size(), vb.size(), fmt::format("{:.3f}", static_cast<double>(at) * 1e-9).c_str(),
                before(va), before(vb));
  }
  return same ? kExitOk : kExitFailure;
}

}  // namespace felis::cli
