// Checks of an OWL file's XML text before SWI-Prolog's parsers read it, for two inputs they
// mishandle: internal entities, which its SGML parser expands without a limit (ten nested
// declarations of ten references each, the "billion laughs", made it allocate gigabytes), and
// numeric literals spelled NaN, which its RDF store replaced by an earlier literal's number.
#pragma once

#include <cstddef>
#include <string>

namespace kpmp {

/// Largest expansion of one internal entity kpmp accepts (characters). RDF/XML files use
/// entities for namespace IRIs, tens of characters long.
inline constexpr std::size_t kMaxEntityExpansion = std::size_t{1} << 20;
/// Largest total expansion of all the entity references of one file (characters).
inline constexpr std::size_t kMaxDocumentExpansion = std::size_t{16} << 20;

/// Throws Error naming `path`, the declaration's line and `key` when an internal entity (general
/// or parameter) expands to more than kMaxEntityExpansion characters or refers to itself, or
/// (naming the line of the use) when the uses of entities in the document add up to more than
/// kMaxDocumentExpansion. A file that cannot be read, or has no internal DTD, passes: reading it
/// is the parser's job.
void checkEntityExpansion(const std::string& path, const std::string& key);

/// Throws Error naming `path`, the literal's line and `key` when an element typed xsd:double,
/// xsd:float, xsd:decimal or an xsd integer type holds no finite number ("NaN", "INF", "0.1x").
/// Literals written with entity or character references are left to the parser.
void checkNumericLiterals(const std::string& path, const std::string& key);

}  // namespace kpmp
