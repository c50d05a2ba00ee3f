#!/usr/bin/env bash
# Runs CMD and prints "exit=<code> <its stdout and stderr>" on one stream, so that a ctest
# PASS_REGULAR_EXPRESSION can check the exit code and the message together.
#   exit_and_output.sh CMD...
out=$("$@" 2>&1)
echo "exit=$? $out"
