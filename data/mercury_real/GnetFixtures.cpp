// Driver that wrote gnet's MercuryDPM fixtures (data/mercury_real/*): 2D discs settling
// under gravity (g = 1 along -y) onto a floor, run to rest. Built against the MercuryDPM
// Kernel library; see data/README.md for the source commit and the exact build steps.
//
//   GnetFixtures flat   -> flat/packing.data, .fstat   bottom InfiniteWall, x periodic
//   GnetFixtures rough  -> rough/packing.data, .fstat  base of fixed particles, side walls
//   GnetFixtures multi  -> multi/packing.data.NNNN,    bottom and side walls,
//                          multi/packing.fstat.NNNN    FileType::MULTIPLE_FILES_PADDED
//   GnetFixtures impact -> impact/packing.data, .fstat bottom and side walls, stopped at
//                          t = 3 while discs still land (damped contacts that separate
//                          have fn < 0)
//   GnetFixtures run    -> run/packing.data, .fstat    as impact, ONE_FILE with 31 output
//                          times t = 0, 0.1, ..., 3 (a run of many frames in one file)
//
//   GnetFixtures walls  -> walls/packing.data, .fstat  as multi (bottom and side walls),
//                          ONE_FILE, and walls/packing.walls: MercuryDPM's own force on
//                          every wall (BaseInteractable::getForce after the last step)
//
// Each run also writes <case>/packing.weight: time and sum of m*|g| over the mobile
// particles, as MercuryDPM computes the masses (2D: m = density * pi * r^2).
#include <Mercury2D.h>
#include <Species/LinearViscoelasticSpecies.h>
#include <Walls/InfiniteWall.h>
#include <Boundaries/PeriodicBoundary.h>
#include <fstream>
#include <random>
#include <string>

class Settle : public Mercury2D
{
public:
    std::string kind;
    unsigned nx = 15, ny = 10;   // mobile discs: nx columns, ny rows (150)
    Mdouble d = 1.0;             // mean diameter

    void setupInitialConditions() override
    {
        std::mt19937 rng(20001);  // fixed seed: the fixtures are reproducible
        std::uniform_real_distribution<Mdouble> poly(0.9, 1.1);
        const Mdouble base = (kind == "rough") ? d : 0.0;  // top of the rough base
        SphericalParticle p;
        p.setSpecies(speciesHandler.getObject(0));
        if (kind == "rough")
        {   // touching fixed discs of diameter d along y = d/2
            for (unsigned k = 0; k < nx; ++k)
            {
                p.setRadius(0.5 * d);
                p.setPosition(Vec3D((k + 0.5) * d, 0.5 * d, 0.0));
                p.setVelocity(Vec3D(0.0, 0.0, 0.0));
                p.fixParticle();
                particleHandler.copyAndAddObject(p);
            }
            p.unfix();
        }
        for (unsigned row = 0; row < ny; ++row)
            for (unsigned k = 0; k < nx; ++k)
            {
                p.setRadius(0.5 * d * poly(rng));
                const Mdouble shift = (row % 2) ? 0.25 * d : -0.25 * d;
                Mdouble x = (k + 0.5) * d + shift;
                if (kind != "flat") x = std::min(std::max(x, 0.56 * d), getXMax() - 0.56 * d);
                p.setPosition(Vec3D(x, base + (row + 0.75) * 1.3 * d, 0.0));
                p.setVelocity(Vec3D(0.0, 0.0, 0.0));
                particleHandler.copyAndAddObject(p);
            }
        InfiniteWall w;
        w.setSpecies(speciesHandler.getObject(0));
        if (kind != "rough")
        {
            w.set(Vec3D(0.0, -1.0, 0.0), Vec3D(0.0, getYMin(), 0.0));
            wallHandler.copyAndAddObject(w);
        }
        if (kind == "flat")
        {
            PeriodicBoundary b;
            b.set(Vec3D(1.0, 0.0, 0.0), getXMin(), getXMax());
            boundaryHandler.copyAndAddObject(b);
        }
        else
        {
            w.set(Vec3D(-1.0, 0.0, 0.0), Vec3D(getXMin(), 0.0, 0.0));
            wallHandler.copyAndAddObject(w);
            w.set(Vec3D(1.0, 0.0, 0.0), Vec3D(getXMax(), 0.0, 0.0));
            wallHandler.copyAndAddObject(w);
        }
    }

    void actionsAfterSolve() override
    {
        Mdouble weight = 0.0, kinetic = 0.0;
        for (BaseParticle* q : particleHandler)
            if (!q->isFixed())
            {
                weight += q->getMass() * getGravity().getLength();
                kinetic += 0.5 * q->getMass() * q->getVelocity().getLengthSquared();
            }
        std::ofstream out(getName() + ".weight");
        out.precision(17);
        out << "# time total_weight kinetic_energy\n" << getTime() << " " << weight << " " << kinetic << "\n";
        if (kind == "walls")
        {   // every wall's force and contact count as MercuryDPM holds them after the last step
            std::ofstream walls(getName() + ".walls");
            walls.precision(17);
            walls << "# time wall fx fy fz contacts (the force on the wall, summed by MercuryDPM)\n";
            for (BaseWall* w : wallHandler)
                walls << getTime() << " " << w->getIndex() << " " << w->getForce().X << " "
                      << w->getForce().Y << " " << w->getForce().Z << " "
                      << w->getInteractions().size() << "\n";
        }
    }
};

int main(int argc, char* argv[])
{
    Settle problem;
    problem.kind = (argc > 1) ? argv[1] : "flat";
    problem.setName(problem.kind + "/packing");
    problem.setSystemDimensions(2);
    problem.setParticleDimensions(2);
    problem.setGravity(Vec3D(0.0, -1.0, 0.0));
    problem.setMin(Vec3D(0.0, 0.0, -0.5));
    problem.setMax(Vec3D(problem.nx * problem.d, 16.0, 0.5));
    LinearViscoelasticSpecies species;
    species.setDensity(1.0);
    const Mdouble tc = 0.02, mass = species.getDensity() * constants::pi * 0.25;
    species.setCollisionTimeAndRestitutionCoefficient(tc, 0.2, mass);
    problem.speciesHandler.copyAndAddObject(species);
    problem.setTimeStep(tc / 50.0);
    const bool run = problem.kind == "run";
    const Mdouble tmax = (problem.kind == "impact" || run) ? 3.0 : 60.0;
    problem.setTimeMax(tmax);
    const unsigned steps = static_cast<unsigned>(tmax / (tc / 50.0));
    const bool multi = problem.kind == "multi";
    // frames at t = 0 and the end (multi: 0, 20, 40, 60; run: every 0.1)
    problem.setSaveCount(multi ? steps / 3 : run ? steps / 30 : steps);
    const FileType type = multi ? FileType::MULTIPLE_FILES_PADDED : FileType::ONE_FILE;
    problem.dataFile.setFileType(type);
    problem.fStatFile.setFileType(type);
    problem.eneFile.setFileType(FileType::NO_FILE);
    problem.restartFile.setFileType(FileType::NO_FILE);
    problem.setParticlesWriteVTK(false);
    problem.wallHandler.setWriteVTK(false);
    problem.solve();  // argv[1] is the case, not a MercuryDPM option
    return 0;
}
