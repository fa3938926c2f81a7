#pragma once
// Text's font caches (cairo's and fontconfig's), shared by every figure.

namespace boldray::figure {

/// Call before the first text is drawn: the caches are let go at exit, once, after the last
/// text (they are meant to live as long as the process, and a leak checker would report them).
void keepFontCaches();

}  // namespace boldray::figure
