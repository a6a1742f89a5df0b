"""The web dashboard: a client of the control plane (``sugar ui``, ``sugar run --ui``).

Modules: :mod:`~sugarcoat.ui.hub` (the live view of the domain), :mod:`~sugarcoat.ui.sampler`
(topic values at a bounded rate), :mod:`~sugarcoat.ui.images` (PNG of pictures),
:mod:`~sugarcoat.ui.model` (graph and forms from the system file), :mod:`~sugarcoat.ui.app`
(the FastAPI app), :mod:`~sugarcoat.ui.server` (uvicorn, address and token rules).
"""

__all__: list[str] = []
