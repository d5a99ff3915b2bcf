"""How many configurations the vectorised engines take per block of work.

The modal, pair and update engines and the panel sums work in blocks of configurations x
frequencies, sized so that a block's work arrays stay in cache. A refined panel
(:meth:`ridecomfort.integration.IntegrationPlan.integrate`) has far fewer nodes than a whole
grid; :func:`block_size` then takes more configurations per block, so that the per-block
overhead (one array operation per matrix entry and step) does not grow as the nodes per call
shrink.
"""
from __future__ import annotations

__all__ = ["block_size"]


def block_size(block: int, nodes: int, nf: int) -> int:
    """Configurations per block for ``nf`` frequencies [-]: ``block`` when ``nf >= nodes``, and
    ``block * nodes / nf`` for fewer, so that a block holds about ``block * nodes``
    configuration-frequencies. Every operation of a block is per configuration, so a
    configuration's result does not depend on the block it is in.

    Parameters
    ----------
    block : int
        Configurations per block at ``nodes`` frequencies or more.
    nodes : int
        Frequencies of a full block.
    nf : int
        Frequencies of this call.
    """
    return max(block, block * nodes // max(min(nf, nodes), 1))
