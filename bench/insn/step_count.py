# gdb script: single-step the first call of the function whose mangled
# name is in $TS_SYMBOL and print how many instructions it retired
# ("COUNT n"). Every instruction counts once, whatever its width, so it
# works for AVX-512 code, which valgrind cannot run.
import os
import gdb

gdb.execute("set pagination off")
gdb.execute("set confirm off")
gdb.execute("set language c")
gdb.execute("break *" + os.environ["TS_SYMBOL"])
gdb.execute("run")
sp = int(gdb.parse_and_eval("$sp"))
ret = int.from_bytes(bytes(gdb.selected_inferior().read_memory(sp, 8)), "little")
n = 0
while True:
    gdb.execute("stepi", to_string=True)
    n += 1
    if int(gdb.parse_and_eval("$pc")) == ret and int(gdb.parse_and_eval("$sp")) > sp:
        break
print("COUNT", n, flush=True)
gdb.execute("kill")
