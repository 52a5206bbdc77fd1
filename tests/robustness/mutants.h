// Seeded, deterministic mutants of text and binary inputs (scenario files, CSVs, replays) for the robustness suite.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ftasim::robustness {

// SplitMix64 (Steele, Lea and Flood 2014): the suite's one generator. Its output is fixed by
// the algorithm for every platform and library, unlike std's distributions, so case k of seed s
// is the same mutant everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }  // [0, n)
  bool chance(unsigned percent) { return below(100) < percent; }

 private:
  std::uint64_t state_;
};

// One mutant: the bytes, and what was done (for the message of a failing case).
struct Mutant {
  std::string bytes;
  std::string what;
};

// A YAML text changed by one to three edits that a careless or hostile user makes: bit flips,
// stray, deleted or control bytes, invalid UTF-8, truncation, lines duplicated, dropped, swapped
// or re-indented (spaces and tabs), numbers replaced by extreme or malformed values, keys
// misspelt, scalars replaced by lists or maps, deep nesting, CR-only or CRLF line ends.
Mutant mutate_yaml(const std::string& text, SplitMix64& rng);

// A CSV table changed the same way, with CSV's own edits (fields added, dropped, emptied).
Mutant mutate_csv(const std::string& text, SplitMix64& rng);

// A binary file changed by bit flips, overwritten or zeroed runs, truncation, appended bytes or
// a copied block.
Mutant mutate_binary(const std::string& bytes, SplitMix64& rng);

// The extreme and malformed values numbers are replaced with.
const std::vector<std::string>& extreme_values();

}  // namespace ftasim::robustness
