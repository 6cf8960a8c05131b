"""Claims about accuracy and speed.

Modules:
    registry       the verification cases by name and number (what --case accepts, --help
                   lists); plain data, so that --help stays instant
    check          the Check row of one verified quantity and the parameters of a hand-built
                   scene, which every case uses
    verify         the verification cases against analytic results, bound to their names
    rolling_cases  the rolling-resistance cases (rolling to a stop, rocking)
    reference      the float64 reference path the kernels are tested against
    stability      where the integrators fail (stability limits)
    bench          the throughput benchmark

May import: every layer but granucol.study, granucol.api and granucol.cli.
"""
