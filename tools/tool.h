/* tool.h -- what mcpm's C tools share (tools/README.md).
 *
 * A tool reports a bad argument or input as one line on stderr, "NAME:
 * message: what", and exits with status 2, as mcpm does for bad input.
 * Stateless; safe from any thread.
 */
#ifndef MCPM_TOOL_H
#define MCPM_TOOL_H

/* Print "prog: msg: what" (": what" only when what is non-NULL) on stderr
 * and return 2, the exit status of bad input: `return tool_die(...)`. */
int tool_die(const char *prog, const char *msg, const char *what);

#endif
