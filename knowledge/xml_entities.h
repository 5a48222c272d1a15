// The entity declarations of an XML file's internal DTD, checked before Prolog's parser sees
// the file. SWI-Prolog's SGML parser expands internal entities without a limit, so ten nested
// declarations of ten references each (the "billion laughs") made it allocate gigabytes.
#pragma once

#include <cstddef>
#include <string>

namespace kpmp {

/// Largest expansion of one internal entity kpmp accepts (characters). RDF/XML files use
/// entities for namespace IRIs, tens of characters long.
inline constexpr std::size_t kMaxEntityExpansion = std::size_t{1} << 20;

/// Throws Error naming `path`, the declaration's line and `key` when an internal entity (general
/// or parameter) expands to more than kMaxEntityExpansion characters or refers to itself. A
/// file that cannot be read, or has no internal DTD, passes: reading it is the parser's job.
void checkEntityExpansion(const std::string& path, const std::string& key);

}  // namespace kpmp
