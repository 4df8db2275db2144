// A global operator new that counts every heap allocation, for the allocation test and the
// benchmarks (link counting_new.cpp into the program to replace the default).
#pragma once

long heap_allocations();  // since program start
