// Linked into every executable of the sanitizer build (-DBLOBCAST_SANITIZE=ON, build-asan): the
// test executables and the blobcast binary they start, whatever environment starts them. Options
// in $ASAN_OPTIONS, $UBSAN_OPTIONS and $LSAN_OPTIONS are read after these and override them.
// docs/reliability.md ("Sanitizers") says why each is here.

// halt/abort on the first report, leaks checked at exit, and
// intercept_tls_get_addr=0: gcc 12's runtime (as LLVM's up to 16) takes a dynamic TLS block that
// malloc placed 16 bytes into a page for a glibc-2.19 block and reads the two words before it as
// the block's range; LeakSanitizer's tracer then scans that garbage range and dies at exit
// ("Tracer caught signal 11: addr=0x2d60"), in the runs whose heap layout draws it. Without the
// interceptor the blocks are ordinary heap chunks reachable from each thread's DTV, and scanned.
extern "C" const char* __asan_default_options()
{
  return "halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=0:strict_string_checks=1:"
         "intercept_tls_get_addr=0";
}

extern "C" const char* __ubsan_default_options() { return "halt_on_error=1:abort_on_error=1:print_stacktrace=1"; }

// The one suppression file (third-party libraries only).
extern "C" const char* __lsan_default_options() { return "suppressions=" BLOBCAST_LSAN_SUPPRESSIONS; }
