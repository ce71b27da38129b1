"""Meta-regularisation (MR) on weights, Yin et al. 2020 ("Meta-learning without memorization").

The thesis (Eq. 3.7) adds beta * KL(q(theta; theta_mu, theta_sigma) || N(0, I)) to the loss, where
theta are the meta-parameters that do not adapt to the task's context. `GaussianWeights` turns the
parameters of one module into such a factorised Gaussian: the module's own parameters are the
means, ``rho`` holds softplus^-1 of the standard deviations (all ``sigma0`` at first; the thesis is
silent on it), `sample` draws weights by reparameterisation for ``torch.func.functional_call`` and
`kl` is the penalty. Predictions use the means (the module as it is).

The module is held, not registered, so the owner's state dict keeps one copy of its weights; the
``rho`` parameters are registered here and must be given to the optimiser.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn

SIGMA0 = 1e-2  # initial posterior standard deviation of every weight


def gaussian_kl(mu: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
    """KL(N(mu, sigma^2) || N(0, 1)) summed over all entries."""
    return (0.5 * (sigma**2 + mu**2 - 1) - torch.log(sigma)).sum()


class GaussianWeights(nn.Module):
    """A factorised Gaussian posterior over the parameters of ``module`` (its means)."""

    def __init__(self, module: nn.Module, sigma0: float = SIGMA0) -> None:
        super().__init__()
        if sigma0 <= 0:
            raise ValueError(f"sigma0 must be positive, got {sigma0}")
        self._module = (module,)  # a tuple: not a registered submodule
        rho0 = math.log(math.expm1(sigma0))
        self.rho = nn.ParameterDict({_key(k): nn.Parameter(torch.full_like(p, rho0))
                                     for k, p in module.named_parameters()})

    def means(self) -> dict[str, torch.Tensor]:
        return dict(self._module[0].named_parameters())

    def sigma(self, name: str) -> torch.Tensor:
        return F.softplus(self.rho[_key(name)])

    def sample(self) -> dict[str, torch.Tensor]:
        """One draw of every parameter, mu + sigma * eps (differentiable in mu and rho)."""
        return {k: m + self.sigma(k) * torch.randn_like(m) for k, m in self.means().items()}

    def kl(self) -> torch.Tensor:
        """KL(q || N(0, I)), summed over every parameter of the module."""
        terms = [gaussian_kl(m, self.sigma(k)) for k, m in self.means().items()]
        return torch.stack(terms).sum()


def _key(name: str) -> str:
    return name.replace(".", "_")  # ParameterDict keys cannot contain dots
