// Text that a client sends and the server repeats (in its log, in events): checked on the way
// in, escaped on the way out, so no client can forge a log line or put invalid UTF-8 on the wire.
#pragma once

#include <string>
#include <string_view>

namespace sph::protocol {

// Well-formed UTF-8 (no overlongs, no surrogates) without C0/C1 control characters or DEL.
bool is_printable_utf8(std::string_view text);

// text with every byte that is not printable UTF-8 written as \xNN (and '\' as \\).
std::string escape_unprintable(std::string_view text);

}  // namespace sph::protocol
