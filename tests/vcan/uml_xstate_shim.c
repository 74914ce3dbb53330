/*
 * LD_PRELOAD shim for user-mode Linux 6.1 (Debian's linux.uml) on hosts with a large XSAVE area.
 *
 * Why: UML 6.1 saves and restores its processes' FPU state with PTRACE_GETREGSET/SETREGSET
 * (NT_X86_XSTATE) using a fixed buffer of its own size. Host kernels only accept SETREGSET with a
 * buffer of exactly the host's full XSAVE size, so on CPUs with AVX-512 or AMX every restore fails
 * with EFAULT ("userspace - ptrace set fp regs failed, errno = 14") and the guest's init dies at
 * once. Newer UML kernels size the buffer from the host; this shim does the same from outside:
 * it reads the full state into a buffer of the host's size, lets UML see/replace the part it
 * knows, and writes the full state back. Everything else goes straight to glibc's ptrace.
 *
 * Test infrastructure only (tests/vcan/run_in_uml.sh preloads it into linux.uml); never linked
 * into any firmware or host program.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <elf.h>
#include <stdarg.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/types.h>
#include <sys/uio.h>

typedef long (*ptrace_fn)(int, pid_t, void *, void *);

/* Larger than any x86 XSAVE area (AMX included: about 11 KiB). UML calls ptrace from one thread. */
static unsigned char full_state[64 * 1024] __attribute__((aligned(64)));

long ptrace(enum __ptrace_request request, ...) {
  va_list ap;
  va_start(ap, request);
  pid_t pid = va_arg(ap, pid_t);
  void *addr = va_arg(ap, void *);
  void *data = va_arg(ap, void *);
  va_end(ap);

  static ptrace_fn real_ptrace = 0;
  if (!real_ptrace) real_ptrace = (ptrace_fn)dlsym(RTLD_NEXT, "ptrace");

  if ((request == PTRACE_GETREGSET || request == PTRACE_SETREGSET) &&
      (unsigned long)addr == NT_X86_XSTATE && data != 0) {
    struct iovec *iov = (struct iovec *)data;
    struct iovec full = {full_state, sizeof full_state};
    long r = real_ptrace(PTRACE_GETREGSET, pid, addr, &full);  /* kernel sets full.iov_len */
    if (r != 0) return r;
    size_t n = iov->iov_len < full.iov_len ? iov->iov_len : full.iov_len;
    if (request == PTRACE_GETREGSET) {
      memcpy(iov->iov_base, full_state, n);
      iov->iov_len = n;
      return 0;
    }
    memcpy(full_state, iov->iov_base, n);
    return real_ptrace(PTRACE_SETREGSET, pid, addr, &full);
  }
  return real_ptrace((int)request, pid, addr, data);
}
