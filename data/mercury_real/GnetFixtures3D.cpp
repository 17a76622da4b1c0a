// Driver that wrote gnet's 3D MercuryDPM fixture (data/mercury_real/spheres_3d/): 300
// frictionless spheres settling under gravity (g = 1 along -z) onto a flat floor
// (InfiniteWall at z = 0), periodic in x and y, run to rest. Built against the MercuryDPM
// Kernel library like GnetFixtures.cpp (see data/README.md); only the final frame is
// written (the .data and .fstat file types stay NO_FILE until the time loop ends).
//
//   GnetFixtures3D   -> spheres_3d/packing.data, .fstat, .weight
//
// packing.weight: the final time, the sum of m*|g| over the particles as MercuryDPM
// computes the masses (3D: m = density * 4/3 pi r^3), and the kinetic energy.
#include <Mercury3D.h>
#include <Species/LinearViscoelasticSpecies.h>
#include <Walls/InfiniteWall.h>
#include <Boundaries/PeriodicBoundary.h>
#include <fstream>
#include <random>
#include <string>

class Settle3D : public Mercury3D
{
public:
    unsigned nx = 5, ny = 5, nz = 12;  // mobile spheres: nx * ny per layer, nz layers (300)
    Mdouble spacing = 1.2;             // lattice spacing in x and y (box width nx * spacing)

    void setupInitialConditions() override
    {
        std::mt19937 rng(30003);  // fixed seed: the fixture is reproducible
        std::uniform_real_distribution<Mdouble> poly(0.9, 1.1), jitter(-0.08, 0.08),
            kick(-0.2, 0.2);
        SphericalParticle p;
        p.setSpecies(speciesHandler.getObject(0));
        for (unsigned k = 0; k < nz; ++k)
            for (unsigned j = 0; j < ny; ++j)
                for (unsigned i = 0; i < nx; ++i)
                {
                    p.setRadius(0.5 * poly(rng));
                    // jittered positions and velocities: frictionless spheres dropped on a
                    // perfect lattice would stack in columns
                    p.setPosition(Vec3D((i + 0.5) * spacing + jitter(rng),
                                        (j + 0.5) * spacing + jitter(rng),
                                        0.8 + k * 1.3 + jitter(rng)));
                    p.setVelocity(Vec3D(kick(rng), kick(rng), kick(rng)));
                    particleHandler.copyAndAddObject(p);
                }
        InfiniteWall w;
        w.setSpecies(speciesHandler.getObject(0));
        w.set(Vec3D(0.0, 0.0, -1.0), Vec3D(0.0, 0.0, getZMin()));
        wallHandler.copyAndAddObject(w);
        PeriodicBoundary b;
        b.set(Vec3D(1.0, 0.0, 0.0), getXMin(), getXMax());
        boundaryHandler.copyAndAddObject(b);
        b.set(Vec3D(0.0, 1.0, 0.0), getYMin(), getYMax());
        boundaryHandler.copyAndAddObject(b);
    }

    void writeOutputFiles() override
    {   // only the final output (after the time loop, getTime() >= getTimeMax()) is written
        if (getTime() >= getTimeMax())
        {
            dataFile.setFileType(FileType::ONE_FILE);
            fStatFile.setFileType(FileType::ONE_FILE);
        }
        Mercury3D::writeOutputFiles();
    }

    void actionsAfterSolve() override
    {
        Mdouble weight = 0.0, kinetic = 0.0;
        for (BaseParticle* q : particleHandler)
        {
            weight += q->getMass() * getGravity().getLength();
            kinetic += 0.5 * q->getMass() * q->getVelocity().getLengthSquared();
        }
        std::ofstream out(getName() + ".weight");
        out.precision(17);
        out << "# time total_weight kinetic_energy\n" << getTime() << " " << weight << " " << kinetic << "\n";
    }
};

int main()
{
    Settle3D problem;
    problem.setName("spheres_3d/packing");
    problem.setSystemDimensions(3);
    problem.setParticleDimensions(3);
    problem.setGravity(Vec3D(0.0, 0.0, -1.0));
    problem.setMin(Vec3D(0.0, 0.0, 0.0));
    problem.setMax(Vec3D(problem.nx * problem.spacing, problem.ny * problem.spacing, 17.0));
    LinearViscoelasticSpecies species;  // frictionless: normal spring and dashpot only
    species.setDensity(1.0);
    const Mdouble tc = 0.02, mass = species.getDensity() * constants::pi / 6.0;  // d = 1
    species.setCollisionTimeAndRestitutionCoefficient(tc, 0.2, mass);
    problem.speciesHandler.copyAndAddObject(species);
    problem.setTimeStep(tc / 50.0);
    problem.setTimeMax(60.0);
    problem.setSaveCount(1000);
    problem.dataFile.setFileType(FileType::NO_FILE);
    problem.fStatFile.setFileType(FileType::NO_FILE);
    problem.eneFile.setFileType(FileType::NO_FILE);
    problem.restartFile.setFileType(FileType::NO_FILE);
    problem.setParticlesWriteVTK(false);
    problem.wallHandler.setWriteVTK(false);
    problem.solve();
    return 0;
}
