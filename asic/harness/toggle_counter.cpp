#include "toggle_counter.hpp"

#include <algorithm>

#include <bit>
#include <cctype>
#include <stdexcept>

namespace nlocsm::asic {

std::string netlist_name(const std::string& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size();) {
    if (v.compare(i, 7, "__DOT__") == 0) {
      out += '.';
      i += 7;
    } else if (i + 5 <= v.size() && v.compare(i, 3, "__0") == 0 &&
               std::isxdigit(static_cast<unsigned char>(v[i + 3])) &&
               std::isxdigit(static_cast<unsigned char>(v[i + 4]))) {
      out += static_cast<char>(std::stoi(v.substr(i + 3, 2), nullptr, 16));
      i += 5;
    } else {
      out += v[i++];
    }
  }
  return out;
}

namespace {

std::size_t words_of(const VerilatedVar& var) {
  switch (var.vltype()) {
    case VLVT_UINT8:
    case VLVT_UINT16:
    case VLVT_UINT32:
      return 1;
    case VLVT_UINT64:
      return 2;
    case VLVT_WDATA:
      return static_cast<std::size_t>((var.packed().elements() + 31) / 32);
    default:
      return 0;
  }
}

std::uint32_t read_word(const std::uint32_t* data, int bits, std::size_t w) {
  // CData and SData are narrower than a word: read only their bytes.
  if (bits <= 8) return *reinterpret_cast<const std::uint8_t*>(data);
  if (bits <= 16) return *reinterpret_cast<const std::uint16_t*>(data);
  return data[w];
}

}  // namespace

ToggleCounter::ToggleCounter(VerilatedContext& context, const std::string& top_scope) {
  const VerilatedScopeNameMap* scopes = context.scopeNameMap();
  if (!scopes) throw std::runtime_error("toggle counter: the model has no scopes (are its nets public?)");
  std::size_t offset = 0;
  for (const auto& [scope_name, scope] : *scopes) {
    VerilatedVarNameMap* vars = scope->varsp();
    if (!vars) continue;
    const std::string sname = scope_name;
    if (sname == top_scope) {
      for (auto& [var_name, var] : *vars) {
        if (var.udims() != 0) continue;  // memories (none in a netlist's top)
        const std::size_t words = words_of(var);
        if (words == 0) continue;
        const int bits = var.packed().elements();
        const int lsb = var.packed().low();
        signals_.push_back({netlist_name(var_name), static_cast<const std::uint32_t*>(var.datap()),
                            bits, lsb, offset});
        offset += static_cast<std::size_t>(bits);
      }
    } else if (sname.rfind(top_scope + ".", 0) == 0) {
      const auto r = vars->find("n_reads");
      const auto w = vars->find("n_writes");
      if (r != vars->end() && w != vars->end()) {
        memories_.push_back({sname.substr(top_scope.size() + 1),
                             static_cast<const std::uint64_t*>(r->second.datap()),
                             static_cast<const std::uint64_t*>(w->second.datap())});
      }
    }
  }
  if (signals_.empty()) {
    std::string known;
    for (const auto& [scope_name, scope] : *scopes) known += std::string(" ") + scope_name;
    throw std::runtime_error("toggle counter: no signals in scope " + top_scope + "; scopes:" + known);
  }
  previous_.assign(offset / 32 + signals_.size() + 1, 0);
  toggles_.assign(offset, 0);
  high_.assign(offset, 0);
}

void ToggleCounter::start() {
  running_ = true;
  clocks_ = 0;
  // A restart (the resident-map frame after its warm-up) counts from zero.
  std::fill(toggles_.begin(), toggles_.end(), 0);
  std::fill(high_.begin(), high_.end(), 0);
  std::size_t p = 0;
  for (const Signal& s : signals_) {
    for (std::size_t w = 0; w < static_cast<std::size_t>((s.bits + 31) / 32); ++w) {
      previous_[p++] = read_word(s.data, s.bits, w);
    }
  }
  for (Memory& m : memories_) m.reads0 = *m.reads, m.writes0 = *m.writes;
}

void ToggleCounter::sample(bool rising) {
  if (!running_) return;
  if (rising) ++clocks_;
  std::size_t p = 0;
  for (const Signal& s : signals_) {
    const std::size_t words = static_cast<std::size_t>((s.bits + 31) / 32);
    for (std::size_t w = 0; w < words; ++w, ++p) {
      std::uint32_t now = read_word(s.data, s.bits, w);
      const int width = std::min(32, s.bits - static_cast<int>(32 * w));
      if (width < 32) now &= (1u << width) - 1u;
      std::uint32_t changed = now ^ previous_[p];
      previous_[p] = now;
      while (changed) {
        const int b = std::countr_zero(changed);
        ++toggles_[s.first + 32 * w + static_cast<std::size_t>(b)];
        changed &= changed - 1;
      }
      if (rising) {
        for (std::uint32_t high = now; high; high &= high - 1) {
          ++high_[s.first + 32 * w + static_cast<std::size_t>(std::countr_zero(high))];
        }
      }
    }
  }
}

void ToggleCounter::detach() {
  if (detached_) return;
  for (Memory& m : memories_) {
    m.reads_final = *m.reads - m.reads0;
    m.writes_final = *m.writes - m.writes0;
    m.reads = m.writes = nullptr;
  }
  for (Signal& s : signals_) s.data = nullptr;
  running_ = false;
  detached_ = true;
}

void ToggleCounter::write(std::ostream& out) const {
  out << "clocks " << clocks_ << "\n";
  for (const Signal& s : signals_) {
    for (int b = 0; b < s.bits; ++b) {
      const std::size_t k = s.first + static_cast<std::size_t>(b);
      if (toggles_[k] == 0 && high_[k] == 0) continue;
      out << "net " << s.name << " " << (s.bits > 1 || s.lsb != 0 ? b + s.lsb : -1) << " "
          << toggles_[k] << " " << high_[k] << "\n";
    }
  }
  for (const Memory& m : memories_) {
    const std::uint64_t reads = detached_ ? m.reads_final : *m.reads - m.reads0;
    const std::uint64_t writes = detached_ ? m.writes_final : *m.writes - m.writes0;
    out << "memory " << m.scope << " " << reads << " " << writes << "\n";
  }
}

}  // namespace nlocsm::asic
