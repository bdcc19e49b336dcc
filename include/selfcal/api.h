/*
 * selfcal/api.h - what every public header wraps its declarations in.
 *
 * libselfcal is compiled with hidden visibility: only what a public header
 * declares between SC_BEGIN_DECLS and SC_END_DECLS is exported from the
 * shared library (internal functions and the generated gravity tables are
 * not).  For C++ callers the same pair gives the declarations C linkage.
 */
#ifndef SELFCAL_API_H
#define SELFCAL_API_H

#if defined(__GNUC__) && __GNUC__ >= 4
#define SC_VISIBILITY_PUSH_ _Pragma("GCC visibility push(default)")
#define SC_VISIBILITY_POP_ _Pragma("GCC visibility pop")
#else
#define SC_VISIBILITY_PUSH_
#define SC_VISIBILITY_POP_
#endif

#ifdef __cplusplus
#define SC_BEGIN_DECLS SC_VISIBILITY_PUSH_ extern "C" {
#define SC_END_DECLS } SC_VISIBILITY_POP_
#else
#define SC_BEGIN_DECLS SC_VISIBILITY_PUSH_
#define SC_END_DECLS SC_VISIBILITY_POP_
#endif

#endif
